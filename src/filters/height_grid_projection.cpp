// Explicit instantiation of HeightGridProjection for PCL's XYZ point types, so users do not
// compile the template (define PCL_NO_PRECOMPILE to use custom point types instead).
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/impl/height_grid_projection.hpp>

#include <pcl/impl/instantiate.hpp>

#include <limits>

namespace predmap::detail {
// A plain loop over the cells, which vectorizes (Eigen's select with a comparison did not:
// a branch per cell, 0.03 ms of the 0.36 on a 200 x 200 grid).
PREDMAP_SIMD_CLONES
void unknownWhereEmpty(float* __restrict cells, std::size_t n) {
  constexpr float kEmpty = -std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < n; ++i)
    cells[i] = cells[i] == kEmpty ? HeightGrid::kUnknown : cells[i];
}
}  // namespace predmap::detail

#ifndef PCL_NO_PRECOMPILE
PCL_INSTANTIATE(HeightGridProjection, PCL_XYZ_POINT_TYPES)
#endif
