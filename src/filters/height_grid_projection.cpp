// Explicit instantiation of HeightGridProjection for PCL's XYZ point types, so users do not
// compile the template (define PCL_NO_PRECOMPILE to use custom point types instead).
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/impl/height_grid_projection.hpp>

#include <pcl/impl/instantiate.hpp>

#include <algorithm>
#include <cmath>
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

// For each pixel, the mean depth over its 3 x 3 window, a neighbour farther than
// tolerance z^2 from the centre's depth z (or missing) counting as the centre itself, as the
// factor z_mean / z that moves its point there along its ray; a missing pixel's factor is
// NaN (its point is not finite either). The differences to the centre are summed, with -0
// for a neighbour left out: adding -0 changes nothing, so AVX-512 masks the adds (one
// instruction a neighbour) instead of selecting. AVX2 and SSE2 select with blends, which GCC
// emits here only because this file is compiled with -fno-trapping-math (src/CMakeLists.txt);
// scripts/check-vectorization fails if that is lost.
PREDMAP_SIMD_CLONES
void smoothDepthRow(const float* __restrict up, const float* __restrict mid,
                    const float* __restrict down, int n, float tolerance, float* __restrict scale) {
  for (int u = 0; u < n; ++u) {
    const float c = mid[u], reach = tolerance * c * c;
    float offset = -0.f;
    const auto add = [&](float w) {
      const float d = w - c;
      offset += std::fabs(d) <= reach ? d : -0.f;
    };
    add(up[u - 1]), add(up[u]), add(up[u + 1]);
    add(mid[u - 1]), add(mid[u + 1]);
    add(down[u - 1]), add(down[u]), add(down[u + 1]);
    scale[u] = 1.f + offset / (9.f * c);
  }
}

PREDMAP_SIMD_CLONES
void placeRow(const ProjectionParams& p, const float* __restrict col, const float* __restrict row,
              const float* __restrict up, const float* __restrict scale, int n,
              int* __restrict cell, float* __restrict height) {
  const float ox = p.ox, oy = p.oy, oz = p.oz;
  const CellOffset offset(p);
  // As projectChunk's loop: a NaN factor or coordinate fails the single range test.
  const auto place = [&](int i, float fc, float fr, float h) {
    cell[i] = offset(fc, fr, h);
    height[i] = h;
  };
  if (scale)
    for (int i = 0; i < n; ++i)
      place(i, scale[i] * col[i] + ox, scale[i] * row[i] + oy, scale[i] * up[i] + oz);
  else
    for (int i = 0; i < n; ++i) place(i, col[i] + ox, row[i] + oy, up[i] + oz);
}
}  // namespace predmap::detail

#ifndef PCL_NO_PRECOMPILE
PCL_INSTANTIATE(HeightGridProjection, PCL_XYZ_POINT_TYPES)
#endif
