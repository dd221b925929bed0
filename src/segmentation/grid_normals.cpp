#include <predmap/common/simd.h>
#include <predmap/segmentation/grid_normals.h>

#include <cmath>
#include <limits>

namespace predmap {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// One interior row; plain restrict pointers so that the loop vectorizes.
PREDMAP_SIMD_CLONES
void normalsRow(const float* __restrict dn, const float* __restrict md,
                const float* __restrict up, float* __restrict nx, float* __restrict ny,
                float* __restrict nz, int cols, float k) {
  for (int c = 1; c < cols - 1; ++c) {
    const float right = dn[c + 1] + md[c + 1] + up[c + 1];
    const float left = dn[c - 1] + md[c - 1] + up[c - 1];
    const float upper = up[c - 1] + up[c] + up[c + 1];
    const float lower = dn[c - 1] + dn[c] + dn[c + 1];
    // 0 * md[c] carries an unknown centre (the only cell in neither sum) into the result.
    const float x = k * (right - left) + 0.f * md[c];
    const float y = k * (upper - lower);
    const float inv = 1.f / std::sqrt(x * x + y * y + 1.f);
    nx[c] = x * inv;
    ny[c] = y * inv;
    nz[c] = inv;
  }
}

void fillRow(GridLayer<float>& layer, int r, float v) {
  float* p = layer.row(r);
  for (int c = 0; c < layer.cols(); ++c) p[c] = v;
}
}  // namespace

void GridNormals::compute(const HeightGrid& grid, NormalGrid& normals) const {
  const GridGeometry& g = grid.geometry();
  if (normals.geometry() != g || normals.nx.size() != g.size()) normals.reset(g);
  const int rows = g.rows(), cols = g.cols();
  const float k = -1.f / (6.f * g.resolution());
  for (int r : {0, rows - 1}) {
    fillRow(normals.nx, r, kNaN);
    fillRow(normals.ny, r, kNaN);
    fillRow(normals.nz, r, kNaN);
  }
  for (int r = 1; r < rows - 1; ++r) {
    float* nx = normals.nx.row(r);
    float* ny = normals.ny.row(r);
    float* nz = normals.nz.row(r);
    nx[0] = ny[0] = nz[0] = kNaN;
    normalsRow(grid.row(r - 1), grid.row(r), grid.row(r + 1), nx, ny, nz, cols, k);
    if (cols > 1) nx[cols - 1] = ny[cols - 1] = nz[cols - 1] = kNaN;
  }
}

}  // namespace predmap
