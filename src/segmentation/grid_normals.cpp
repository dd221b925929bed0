#include <predmap/common/error.h>
#include <predmap/common/simd.h>
#include <predmap/segmentation/grid_normals.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace predmap {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// One interior row; plain restrict pointers so that the loop vectorizes.
PREDMAP_SIMD_CLONES
void normalsRow(const float* __restrict dn, const float* __restrict md, const float* __restrict up,
                float* __restrict nx, float* __restrict ny, float* __restrict nz, int cols,
                float k) {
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

// Whether a row holds a NaN: an integer OR-reduction over the bit patterns (exponent all
// ones, mantissa non-zero), which vectorizes where a float test would not.
bool rowHasNaN(const float* __restrict p, int n) {
  std::uint32_t any = 0;
  for (int i = 0; i < n; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, p + i, sizeof bits);
    any |= static_cast<std::uint32_t>((bits & 0x7fffffffu) > 0x7f800000u);
  }
  return any != 0;
}

void fillRow(GridLayer<float>& layer, int r, float v) {
  float* p = layer.row(r);
  for (int c = 0; c < layer.cols(); ++c) p[c] = v;
}
}  // namespace

void GridNormals::setMinKnown(int n) {
  if (n < 3 || n > 9)
    detail::throwInvalid("GridNormals::setMinKnown", "min_known", n, "must be in [3, 9]");
  min_known_ = n;
}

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
  if (min_known_ < 9) fillPartialWindows(grid, normals);
}

// Least squares of z = a x + b y + h over the known cells of the window (x, y in cells):
// the normal equations' 3x3 system, solved by Cramer's rule; the normal is (-a, -b, c)
// with the slopes per metre. The known cells must span both axes (a non-zero determinant).
void GridNormals::fillPartialWindows(const HeightGrid& grid, NormalGrid& normals) const {
  const int rows = grid.rows(), cols = grid.cols();
  const float inv_res = 1.f / grid.geometry().resolution();
  // Only rows next to an unknown cell can have a partial window: skip the rest (a fully
  // known grid costs one vectorized scan).
  const auto row_has_nan = [&](int r) { return rowHasNaN(grid.row(r), cols); };
  bool prev = row_has_nan(0), cur = rows > 1 && row_has_nan(1);
  for (int r = 1; r < rows - 1; ++r) {
    const bool next = row_has_nan(r + 1);
    const bool partial = prev || cur || next;
    prev = cur;
    cur = next;
    if (!partial) continue;
    const float* md = grid.row(r);
    float* nx = normals.nx.row(r);
    float* ny = normals.ny.row(r);
    float* nz = normals.nz.row(r);
    for (int c = 1; c < cols - 1; ++c) {
      if (!std::isnan(nz[c]) || std::isnan(md[c])) continue;
      double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sz = 0, sxz = 0, syz = 0;
      for (int dr = -1; dr <= 1; ++dr) {
        const float* row = grid.row(r + dr);
        for (int dc = -1; dc <= 1; ++dc) {
          const double z = row[c + dc] - md[c];  // relative to the centre: better conditioned
          if (std::isnan(z)) continue;
          n += 1, sx += dc, sy += dr, sxx += dc * dc, syy += dr * dr, sxy += dc * dr;
          sz += z, sxz += dc * z, syz += dr * z;
        }
      }
      if (n < min_known_) continue;
      // | sxx sxy sx | |a|   |sxz|
      // | sxy syy sy | |b| = |syz|
      // | sx  sy  n  | |h|   |sz |
      const double det =
          sxx * (syy * n - sy * sy) - sxy * (sxy * n - sy * sx) + sx * (sxy * sy - syy * sx);
      if (!(std::abs(det) > 1e-6)) continue;  // all known cells on one line
      const double a =
          (sxz * (syy * n - sy * sy) - sxy * (syz * n - sy * sz) + sx * (syz * sy - syy * sz)) /
          det;
      const double b =
          (sxx * (syz * n - sz * sy) - sxz * (sxy * n - sy * sx) + sx * (sxy * sz - syz * sx)) /
          det;
      const float gx = static_cast<float>(a) * inv_res, gy = static_cast<float>(b) * inv_res;
      const float inv = 1.f / std::sqrt(gx * gx + gy * gy + 1.f);
      nx[c] = -gx * inv;
      ny[c] = -gy * inv;
      nz[c] = inv;
    }
  }
}

}  // namespace predmap
