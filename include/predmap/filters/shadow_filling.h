#pragma once
/// \file shadow_filling.h
/// \brief ShadowFilling: unknown cells of the local grid (occlusion shadows, missing depth)
/// filled from the global map's height raster, with a layer that marks them.

#include <predmap/grid/grid_layer.h>

#include <memory>

namespace predmap {

/// Fills every unknown (NaN) cell of a height grid for which the raster (same geometry)
/// knows a height, and marks it in the filled layer (1 = filled from the global map,
/// 0 = measured or still unknown). Cells that the raster does not know stay unknown.
class ShadowFilling {
public:
  using Ptr = std::shared_ptr<ShadowFilling>;
  using ConstPtr = std::shared_ptr<const ShadowFilling>;

  /// Throws predmap::Error if the raster's geometry differs from the grid's. Returns the
  /// number of cells filled.
  std::size_t fill(HeightGrid& grid, const HeightGrid& raster, MaskGrid& filled) const;
};

}  // namespace predmap
