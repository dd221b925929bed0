#include <predmap/common/error.h>
#include <predmap/grid/grid_geometry.h>

namespace predmap {

GridGeometry::GridGeometry(const Position& origin, float resolution, int rows, int cols,
                           std::int64_t max_cells)
    : origin_(origin), resolution_(resolution), rows_(rows), cols_(cols) {
  constexpr const char* where = "GridGeometry";
  if (!std::isfinite(origin.x()))
    detail::throwInvalid(where, "origin.x", origin.x(), "is not finite");
  if (!std::isfinite(origin.y()))
    detail::throwInvalid(where, "origin.y", origin.y(), "is not finite");
  if (!(resolution > 0.f) || !std::isfinite(resolution))
    detail::throwInvalid(where, "resolution", resolution, "must be finite and > 0");
  if (resolution < kMinResolution || resolution > kMaxResolution)
    detail::throwInvalid(where, "resolution", resolution, "must be in [0.0001, 1000] m");
  if (rows <= 0) detail::throwInvalid(where, "rows", rows, "must be > 0");
  if (cols <= 0) detail::throwInvalid(where, "cols", cols, "must be > 0");
  if (max_cells <= 0) detail::throwInvalid(where, "max_cells", max_cells, "must be > 0");
  const std::int64_t cells = static_cast<std::int64_t>(rows) * cols;
  if (cells > max_cells)
    detail::throwInvalid(where, "rows * cols", cells,
                         ("exceeds max_cells = " + std::to_string(max_cells)).c_str());
}

GridGeometry GridGeometry::centredOn(const Position& centre, float resolution, int rows, int cols,
                                     std::int64_t max_cells) {
  // Validate through the constructor first so that a bad resolution is reported as such
  // instead of producing a NaN origin.
  GridGeometry g(Position::Zero(), resolution, rows, cols, max_cells);
  if (!centre.allFinite())
    detail::throwInvalid("GridGeometry::centredOn", "centre", centre.transpose(), "is not finite");
  return GridGeometry(centre - 0.5f * g.length(), resolution, rows, cols, max_cells);
}

}  // namespace predmap
