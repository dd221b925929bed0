#pragma once
/// \file grid_geometry.h
/// \brief Placement of a 2D grid in the map frame and conversion between world and cells.

#include <predmap/grid/types.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace predmap {

/// Placement of a rows x cols grid of square cells in the map frame.
///
/// The origin is the minimum corner (smallest x and y) of cell (0, 0). Column c covers
/// x in [origin.x + c*res, origin.x + (c+1)*res), row r covers the same interval in y.
/// The constructor validates every parameter and throws predmap::Error on bad values.
class GridGeometry {
public:
  /// Default limit on rows * cols (4096 x 4096 cells, 64 MiB per float layer).
  static constexpr std::int64_t kDefaultMaxCells = 4096LL * 4096LL;

  /// Cell sizes outside [kMinResolution, kMaxResolution] m are unit mistakes (a grid of
  /// 0.01 mm or 1 km cells); the bound also keeps every cell index of a point in range.
  static constexpr float kMinResolution = 1e-4f;
  static constexpr float kMaxResolution = 1e3f;

  /// An empty 0 x 0 geometry; only useful as a placeholder to assign to.
  GridGeometry() = default;

  /// A fixed window. Throws predmap::Error for a non-finite origin, a resolution outside
  /// [kMinResolution, kMaxResolution], rows or cols <= 0, or rows * cols above max_cells.
  GridGeometry(const Position& origin, float resolution, int rows, int cols,
               std::int64_t max_cells = kDefaultMaxCells);

  /// A window of rows x cols cells centred on a (robot) position.
  static GridGeometry centredOn(const Position& centre, float resolution, int rows, int cols,
                                std::int64_t max_cells = kDefaultMaxCells);

  const Position& origin() const { return origin_; }
  float resolution() const { return resolution_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  std::size_t size() const { return static_cast<std::size_t>(rows_) * cols_; }
  /// Extent of the window in x and y, metres.
  Length length() const { return Length(cols_ * resolution_, rows_ * resolution_); }
  /// Centre of the window in the map frame.
  Position centre() const { return origin_ + 0.5f * length(); }

  /// True if the cell index lies in the grid.
  bool contains(const Index& i) const {
    return i.row >= 0 && i.row < rows_ && i.col >= 0 && i.col < cols_;
  }
  /// The cell that contains position p; false (and index untouched) if p is outside or not
  /// finite.
  bool index(const Position& p, Index& i) const {
    const float fc = (p.x() - origin_.x()) / resolution_;
    const float fr = (p.y() - origin_.y()) / resolution_;
    if (!(fc >= 0.f && fc < cols_ && fr >= 0.f && fr < rows_)) return false;
    i = Index(static_cast<int>(fr), static_cast<int>(fc));
    return true;
  }
  /// Centre of cell i in the map frame (defined for any i, also outside the grid).
  Position cellCentre(const Index& i) const {
    return Position(origin_.x() + (i.col + 0.5f) * resolution_,
                    origin_.y() + (i.row + 0.5f) * resolution_);
  }
  /// Row-major linear offset of cell i.
  std::size_t offset(const Index& i) const {
    return static_cast<std::size_t>(i.row) * cols_ + i.col;
  }

  /// This geometry moved by whole cells: by is the cell offset (rows, cols) of other's
  /// origin from this one's; true if other has the same size and resolution and its origin
  /// lies a whole number of cells away (to a thousandth of a cell), false otherwise (and by
  /// untouched).
  bool wholeCellOffset(const GridGeometry& other, Index& by) const {
    if (other.rows_ != rows_ || other.cols_ != cols_ || other.resolution_ != resolution_)
      return false;
    const double dc = (static_cast<double>(other.origin_.x()) - origin_.x()) / resolution_,
                 dr = (static_cast<double>(other.origin_.y()) - origin_.y()) / resolution_;
    const double rc = std::round(dc), rr = std::round(dr);
    if (!(std::abs(dc - rc) <= 1e-3 && std::abs(dr - rr) <= 1e-3) ||
        !(std::abs(rc) < 1e9 && std::abs(rr) < 1e9))
      return false;
    by = Index(static_cast<int>(rr), static_cast<int>(rc));
    return true;
  }
  /// The geometry moved by `by` cells (rows, cols): the origin moves by whole cells.
  GridGeometry moved(const Index& by) const {
    GridGeometry g = *this;
    g.origin_ += resolution_ * Position(static_cast<float>(by.col), static_cast<float>(by.row));
    return g;
  }

  bool operator==(const GridGeometry& o) const {
    return origin_ == o.origin_ && resolution_ == o.resolution_ && rows_ == o.rows_ &&
           cols_ == o.cols_;
  }
  bool operator!=(const GridGeometry& o) const { return !(*this == o); }

private:
  Position origin_ = Position::Zero();
  float resolution_ = 1.f;
  int rows_ = 0;
  int cols_ = 0;
};

}  // namespace predmap
