#include <predmap/common/error.h>
#include <predmap/common/simd.h>
#include <predmap/prediction/edge_distance.h>

#include <algorithm>
#include <cmath>

namespace predmap {

void EdgeDistance::edges(const LabelGrid& labels, MaskGrid& edges) {
  const int rows = labels.rows(), cols = labels.cols();
  edges.reset(labels.geometry(), 0);
  for (int r = 0; r < rows; ++r) {
    const std::uint32_t* l = labels.row(r);
    std::uint8_t* e = edges.row(r);
    // Horizontal neighbours: mark both cells of every differing pair.
    for (int c = 0; c + 1 < cols; ++c) {
      const std::uint8_t d = l[c] != l[c + 1];
      e[c] |= d;
      e[c + 1] |= d;
    }
    if (r + 1 < rows) {  // vertical neighbours
      const std::uint32_t* u = labels.row(r + 1);
      std::uint8_t* eu = edges.row(r + 1);
      for (int c = 0; c < cols; ++c) {
        const std::uint8_t d = l[c] != u[c];
        e[c] |= d;
        eu[c] |= d;
      }
    }
  }
}

namespace {

// The horizontal pass over one row: out[c] = min over |o| <= cap of o^2 + v[c + o], with v
// padded by cap values of +inf (well, (cap + 1)^2) on both sides.
PREDMAP_SIMD_CLONES
void rowPass(const float* padded, int cols, int cap, float* out) {
  for (int c = 0; c < cols; ++c) out[c] = padded[c + cap];
  for (int o = 1; o <= cap; ++o) {
    const float o2 = static_cast<float>(o) * o;
    const float* left = padded + cap - o;
    const float* right = padded + cap + o;
    for (int c = 0; c < cols; ++c) out[c] = std::min(out[c], o2 + std::min(left[c], right[c]));
  }
  const float cap_f = static_cast<float>(cap);
  for (int c = 0; c < cols; ++c) out[c] = std::min(std::sqrt(out[c]), cap_f);
}

}  // namespace

void EdgeDistance::compute(const std::uint8_t* seeds, int rows, int cols, int cap_cells, float* out) {
  if (cap_cells < 0) detail::throwInvalid("EdgeDistance::compute", "cap_cells", cap_cells, "must be >= 0");
  if (rows <= 0 || cols <= 0) return;
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  const float far = static_cast<float>(cap_cells + 1);
  vsq_.resize(n);
  // Vertical distance to the nearest seed in the column, capped at cap + 1: a top-down and
  // a bottom-up sweep, each streaming whole rows.
  for (int c = 0; c < cols; ++c) vsq_[c] = seeds[c] ? 0.f : far;
  for (int r = 1; r < rows; ++r) {
    const std::uint8_t* s = seeds + static_cast<std::size_t>(r) * cols;
    float* v = vsq_.data() + static_cast<std::size_t>(r) * cols;
    const float* up = v - cols;
    for (int c = 0; c < cols; ++c) v[c] = s[c] ? 0.f : std::min(up[c] + 1.f, far);
  }
  for (int r = rows - 2; r >= 0; --r) {
    float* v = vsq_.data() + static_cast<std::size_t>(r) * cols;
    const float* down = v + cols;
    for (int c = 0; c < cols; ++c) v[c] = std::min(v[c], down[c] + 1.f);
  }
  padded_.assign(static_cast<std::size_t>(cols) + 2 * cap_cells, far * far);
  for (int r = 0; r < rows; ++r) {
    const float* v = vsq_.data() + static_cast<std::size_t>(r) * cols;
    float* p = padded_.data() + cap_cells;
    for (int c = 0; c < cols; ++c) p[c] = v[c] * v[c];
    rowPass(padded_.data(), cols, cap_cells, out + static_cast<std::size_t>(r) * cols);
  }
}

void EdgeDistance::compute(const LabelGrid& labels, float radius, DistanceGrid& out) {
  if (!(radius >= 0.f) || !std::isfinite(radius))
    detail::throwInvalid("EdgeDistance::compute", "radius", radius, "must be finite and >= 0");
  const float res = labels.geometry().resolution();
  edges(labels, edges_);
  out.reset(labels.geometry(), 0.f);
  const int cap = static_cast<int>(std::ceil(radius / res));
  compute(edges_.data().data(), labels.rows(), labels.cols(), cap, out.data().data());
  out.data() = (out.data() * res).min(radius);
}

}  // namespace predmap
