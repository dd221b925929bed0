#pragma once
/// \file types.h
/// \brief The grid module's basic names, defined once: Index, Position, Length and Layer.

#include <Eigen/Core>
#include <cstdint>

namespace predmap {

/// A cell index. Rows run along the map's y axis, columns along its x axis, so a cell's
/// row goes with a position's y: the fields are named for what they are, not x and y.
struct Index {
  int row = 0;
  int col = 0;
  constexpr Index() = default;
  constexpr Index(int r, int c) : row(r), col(c) {}
  static constexpr Index Zero() { return {}; }
  friend constexpr bool operator==(const Index& a, const Index& b) {
    return a.row == b.row && a.col == b.col;
  }
  friend constexpr bool operator!=(const Index& a, const Index& b) { return !(a == b); }
  friend constexpr Index operator+(const Index& a, const Index& b) {
    return {a.row + b.row, a.col + b.col};
  }
  friend constexpr Index operator-(const Index& a, const Index& b) {
    return {a.row - b.row, a.col - b.col};
  }
  /// Both fields moved by n, or divided by n (a box's centre: (lo + hi) / 2).
  friend constexpr Index operator+(const Index& a, int n) { return {a.row + n, a.col + n}; }
  friend constexpr Index operator-(const Index& a, int n) { return {a.row - n, a.col - n}; }
  friend constexpr Index operator/(const Index& a, int n) { return {a.row / n, a.col / n}; }
  /// The field-wise minimum and maximum (growing a bounding box).
  constexpr Index min(const Index& o) const {
    return {row < o.row ? row : o.row, col < o.col ? col : o.col};
  }
  constexpr Index max(const Index& o) const {
    return {row > o.row ? row : o.row, col > o.col ? col : o.col};
  }
};
/// A position in the map frame, metres.
using Position = Eigen::Vector2f;
/// A 2D extent (x, y), metres.
using Length = Eigen::Vector2f;

/// Contiguous row-major storage of one value per cell. Cell (r, c) is at data()[r * cols + c],
/// so whole layers can be used in Eigen expressions and rows can be streamed by hot loops.
template <typename T>
using Layer = Eigen::Array<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Per-cell surface class, shared by the segmentation and prediction stages.
enum class CellClass : std::uint8_t { Unknown = 0, Planar = 1, NonPlanar = 2 };

}  // namespace predmap
