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
/// Cells without a normal get NaN in all three components:
/// - border cells (their window reaches past the grid), and
/// - cells whose 3x3 window holds an unknown (NaN) height.
/// Unknown cells are expected to be filled (ShadowFilling) before normals are computed;
/// a normal is never guessed from a partial window. The loops are branchless over whole
/// rows and NaN propagates arithmetically, so they vectorize.
class GridNormals {
public:
  using Ptr = std::shared_ptr<GridNormals>;
  using ConstPtr = std::shared_ptr<const GridNormals>;

  /// Computes the normals of grid into normals (resized to the grid's geometry).
  void compute(const HeightGrid& grid, NormalGrid& normals) const;
};

}  // namespace predmap
