#pragma once
/// \file grid_layer.h
/// \brief GridLayer<T>: one typed value per cell of a GridGeometry, and the named layer types
/// that the stages of the cycle use (heights, labels, classes, normals, masks, distances).

#include <predmap/grid/grid_geometry.h>
#include <predmap/grid/types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace predmap {

/// One value of type T per cell, in contiguous row-major storage, with the geometry that
/// places it in the map. data() is an Eigen array, so whole-layer Eigen expressions work:
/// `grid.data() = grid.data().max(0.f);`. Hot loops should use row pointers (row(r)), not
/// per-cell accessors.
template <typename T>
class GridLayer {
public:
  using value_type = T;

  GridLayer() = default;
  /// A layer over the geometry with every cell set to fill.
  explicit GridLayer(const GridGeometry& geometry, T fill = T())
      : geometry_(geometry), data_(Layer<T>::Constant(geometry.rows(), geometry.cols(), fill)) {}

  const GridGeometry& geometry() const { return geometry_; }
  int rows() const { return geometry_.rows(); }
  int cols() const { return geometry_.cols(); }
  std::size_t size() const { return geometry_.size(); }

  /// Change the geometry; storage is reallocated only when the cell count changes, and every
  /// cell is set to fill.
  void reset(const GridGeometry& geometry, T fill = T()) {
    geometry_ = geometry;
    data_.resize(geometry.rows(), geometry.cols());
    data_.setConstant(fill);
  }

  Layer<T>& data() { return data_; }
  const Layer<T>& data() const { return data_; }

  /// Exchanges geometry and storage with other (no copy, no allocation).
  void swap(GridLayer& other) noexcept {
    std::swap(geometry_, other.geometry_);
    data_.swap(other.data_);
  }

  T& operator()(int row, int col) { return data_(row, col); }
  const T& operator()(int row, int col) const { return data_(row, col); }
  T& operator()(const Index& i) { return data_(i.row, i.col); }
  const T& operator()(const Index& i) const { return data_(i.row, i.col); }

  /// Pointer to the first cell of a row (cols() contiguous values).
  T* row(int r) { return data_.data() + static_cast<std::size_t>(r) * cols(); }
  const T* row(int r) const { return data_.data() + static_cast<std::size_t>(r) * cols(); }

private:
  GridGeometry geometry_;
  Layer<T> data_;
};

/// Cell heights in metres in the map frame; NaN marks an unknown cell.
class HeightGrid : public GridLayer<float> {
public:
  static constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();
  HeightGrid() = default;
  /// A grid with every cell unknown.
  explicit HeightGrid(const GridGeometry& geometry) : GridLayer<float>(geometry, kUnknown) {}
  /// A grid with every cell at the given height.
  HeightGrid(const GridGeometry& geometry, float fill) : GridLayer<float>(geometry, fill) {}
  /// Number of cells with a finite height.
  std::size_t countKnown() const { return static_cast<std::size_t>(data().isFinite().count()); }
  /// Whether any cell has a finite height: blocks of 64 cells in a loop that vectorizes,
  /// up to the first block with one (a camera frame's grid has one early).
  bool anyKnown() const {
    const float* h = data().data();
    const std::size_t n = size();
    constexpr std::size_t kBlock = 64;
    for (std::size_t i = 0; i < n; i += kBlock) {
      bool any = false;
      for (std::size_t j = i; j < std::min(n, i + kBlock); ++j)
        any |= std::abs(h[j]) <= std::numeric_limits<float>::max();  // false for NaN and inf
      if (any) return true;
    }
    return false;
  }
};

/// Segment id per cell (0 = no segment).
using LabelGrid = GridLayer<std::uint32_t>;
/// Planar / non-planar / unknown per cell.
using ClassGrid = GridLayer<CellClass>;
/// A 0/1 flag per cell, e.g. "filled from the global map".
using MaskGrid = GridLayer<std::uint8_t>;
/// Distance to the nearest segment edge in metres, capped at an inflation radius.
using DistanceGrid = GridLayer<float>;

/// Unit surface normals, one per cell, as three contiguous component layers (structure of
/// arrays, so per-row loops vectorize). NaN components mark cells without a normal.
struct NormalGrid {
  GridLayer<float> nx, ny, nz;
  NormalGrid() = default;
  explicit NormalGrid(const GridGeometry& g) { reset(g); }
  void reset(const GridGeometry& g) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    nx.reset(g, nan);
    ny.reset(g, nan);
    nz.reset(g, nan);
  }
  const GridGeometry& geometry() const { return nx.geometry(); }
};

}  // namespace predmap
