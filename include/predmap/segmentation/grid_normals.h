#pragma once
/// \file grid_normals.h
/// \brief GridNormals: the closed-form least-squares normal of each cell's 3x3 patch.

#include <predmap/grid/grid_layer.h>

#include <memory>

namespace predmap {

/// Per cell, fits the plane x*nx + y*ny + z + n0 = 0 to the 3x3 patch centred at the cell.
/// With the patch centred at the origin the least-squares system is diagonal
/// (sum x^2 = sum y^2 = 6c^2 for resolution c), so
///   nx = -(sum of the right column - sum of the left column) / (6c),
///   ny = -(sum of the upper row - sum of the lower row) / (6c),
/// and the normal is (nx, ny, 1) normalized (it always points up, nz > 0). "Upper" is the
/// row of larger y, i.e. the next row index.
///
/// A known cell whose window holds unknown heights (sparse far rays, sensor stripes,
/// shadow borders) gets the least-squares plane of the known cells of its window, if there
/// are at least min_known of them (default 5 of 9) and they span both axes; so a normal
/// does not vanish for want of one ray.
///
/// Cells without a normal get NaN in all three components: border cells (their window
/// reaches past the grid), unknown cells, and cells with fewer known neighbours. The full
/// windows' loop is branchless over whole rows (NaN propagates arithmetically, so it
/// vectorizes); the partial windows are a second pass over the cells it left NaN.
class GridNormals {
public:
  using Ptr = std::shared_ptr<GridNormals>;
  using ConstPtr = std::shared_ptr<const GridNormals>;

  /// Known cells of a 3x3 window needed for a normal, in [3, 9]; 9 = full windows only.
  /// Throws predmap::Error outside that range.
  void setMinKnown(int n);
  int getMinKnown() const { return min_known_; }

  /// Computes the normals of grid into normals (resized to the grid's geometry).
  void compute(const HeightGrid& grid, NormalGrid& normals) const;

private:
  void fillPartialWindows(const HeightGrid& grid, NormalGrid& normals) const;
  int min_known_ = 5;
};

}  // namespace predmap
