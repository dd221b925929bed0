#include <predmap/common/error.h>
#include <predmap/common/simd.h>
#include <predmap/segmentation/grid_normals.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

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

namespace {
// The least-squares plane z = a x + b y + h over the known cells of a 3x3 window (x, y in
// cells, z relative to the known centre) is linear in the z: a = sum wa[k] z[k] and
// b = sum wb[k] z[k] over the eight neighbours k, with weights that depend only on which
// of them are known. So they are solved once per mask (the normal equations' 3x3 system by
// Cramer's rule), not once per cell.
struct PartialFit {
  int known = 0;          // cells known, the centre included
  bool solvable = false;  // the known cells span both axes (a non-zero determinant)
  double wa[8] = {}, wb[8] = {};
};
constexpr int kDr[8] = {-1, -1, -1, 0, 0, 1, 1, 1};  // neighbour k's offset
constexpr int kDc[8] = {-1, 0, 1, -1, 1, -1, 0, 1};

PartialFit solveMask(unsigned mask) {
  PartialFit f;
  double n = 1, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;  // the centre: n only
  for (int k = 0; k < 8; ++k)
    if (mask >> k & 1u)
      n += 1, sx += kDc[k], sy += kDr[k], sxx += kDc[k] * kDc[k], syy += kDr[k] * kDr[k],
          sxy += kDc[k] * kDr[k];
  f.known = static_cast<int>(n);
  // | sxx sxy sx | |a|   |sxz|
  // | sxy syy sy | |b| = |syz|
  // | sx  sy  n  | |h|   |sz |
  const double det =
      sxx * (syy * n - sy * sy) - sxy * (sxy * n - sy * sx) + sx * (sxy * sy - syy * sx);
  f.solvable = std::abs(det) > 1e-6;  // else all known cells on one line
  if (!f.solvable) return f;
  for (int k = 0; k < 8; ++k) {
    if (!(mask >> k & 1u)) continue;
    const double dc = kDc[k], dr = kDr[k];  // cell k's share of sxz, syz and sz
    f.wa[k] = (dc * (syy * n - sy * sy) - sxy * (dr * n - sy) + sx * (dr * sy - syy)) / det;
    f.wb[k] = (sxx * (dr * n - sy) - dc * (sxy * n - sy * sx) + sx * (sxy - dr * sx)) / det;
  }
  return f;
}

const PartialFit* partialFits() {
  static const std::vector<PartialFit> fits = [] {
    std::vector<PartialFit> t(256);
    for (unsigned m = 0; m < 256; ++m) t[m] = solveMask(m);
    return t;
  }();
  return fits.data();
}
}  // namespace

// Cells whose window holds an unknown cell: the plane through the known ones (see
// PartialFit); the normal is (-a, -b, 1) with the slopes per metre, normalized.
void GridNormals::fillPartialWindows(const HeightGrid& grid, NormalGrid& normals) const {
  const int rows = grid.rows(), cols = grid.cols();
  const float inv_res = 1.f / grid.geometry().resolution();
  const PartialFit* fits = partialFits();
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
    const float* up = grid.row(r - 1);  // kDr -1
    const float* dn = grid.row(r + 1);
    float* nx = normals.nx.row(r);
    float* ny = normals.ny.row(r);
    float* nz = normals.nz.row(r);
    for (int c = 1; c < cols - 1; ++c) {
      if (!std::isnan(nz[c]) || std::isnan(md[c])) continue;
      const float v[8] = {up[c - 1], up[c],     up[c + 1], md[c - 1],
                          md[c + 1], dn[c - 1], dn[c],     dn[c + 1]};
      unsigned mask = 0;
      double z[8];
      for (int k = 0; k < 8; ++k) {
        const float d = v[k] - md[c];  // relative to the centre: better conditioned
        const bool known = !std::isnan(d);
        mask |= static_cast<unsigned>(known) << k;
        z[k] = known ? d : 0.0;
      }
      const PartialFit& f = fits[mask];
      if (f.known < min_known_ || !f.solvable) continue;
      double a = 0, b = 0;
      for (int k = 0; k < 8; ++k) a += f.wa[k] * z[k], b += f.wb[k] * z[k];
      const float gx = static_cast<float>(a) * inv_res, gy = static_cast<float>(b) * inv_res;
      const float inv = 1.f / std::sqrt(gx * gx + gy * gy + 1.f);
      nx[c] = -gx * inv;
      ny[c] = -gy * inv;
      nz[c] = inv;
    }
  }
}

}  // namespace predmap
