#include <predmap/common/error.h>
#include <predmap/common/simd.h>
#include <predmap/prediction/edge_distance.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace predmap {

namespace {

// The kernels here stop at AVX2 (PREDMAP_SIMD_CLONES_AVX2): with AVX-512 clones the
// prediction stage measured 24% slower on fig5 (0.105 -> 0.130 ms, AMD Zen 5), where the
// other stages' kernels gained.

// One row of the edge mask: a cell is an edge if its left, right, lower or upper neighbour
// (inside the grid) has another label. Separate inputs and output, so that it vectorizes.
PREDMAP_SIMD_CLONES_AVX2
void edgeRow(const std::uint32_t* __restrict l, const std::uint32_t* __restrict down,
             const std::uint32_t* __restrict up, int cols, std::uint8_t* __restrict e) {
  e[0] = cols > 1 && l[0] != l[1];
  for (int c = 1; c + 1 < cols; ++c) e[c] = (l[c] != l[c - 1]) | (l[c] != l[c + 1]);
  if (cols > 1) e[cols - 1] = l[cols - 1] != l[cols - 2];
  if (down)
    for (int c = 0; c < cols; ++c) e[c] |= l[c] != down[c];
  if (up)
    for (int c = 0; c < cols; ++c) e[c] |= l[c] != up[c];
}

}  // namespace

void EdgeDistance::edges(const LabelGrid& labels, MaskGrid& edges) {
  const int rows = labels.rows(), cols = labels.cols();
  edges.reset(labels.geometry(), 0);
  for (int r = 0; r < rows; ++r)
    edgeRow(labels.row(r), r > 0 ? labels.row(r - 1) : nullptr,
            r + 1 < rows ? labels.row(r + 1) : nullptr, cols, edges.row(r));
}

namespace {

// The horizontal pass over one row: out[c] = min over |o| <= cap of o^2 + v[c + o], with v
// padded by cap values of +inf (well, (cap + 1)^2) on both sides.
PREDMAP_SIMD_CLONES_AVX2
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

// The same in 16-bit integers (twice the lanes), for caps up to kMaxIntegerCap, where
// o^2 + v^2 stays below 65536.
PREDMAP_SIMD_CLONES_AVX2
void rowPass16(const std::uint16_t* __restrict padded, int cols, int cap, float scale, float limit,
               float* __restrict out, std::uint16_t* __restrict best) {
  for (int c = 0; c < cols; ++c) best[c] = padded[c + cap];
  for (int o = 1; o <= cap; ++o) {
    const std::uint16_t o2 = static_cast<std::uint16_t>(o * o);
    const std::uint16_t* left = padded + cap - o;
    const std::uint16_t* right = padded + cap + o;
    for (int c = 0; c < cols; ++c)
      best[c] = std::min<std::uint16_t>(
          best[c], static_cast<std::uint16_t>(o2 + std::min(left[c], right[c])));
  }
  for (int c = 0; c < cols; ++c)
    out[c] = std::min(std::sqrt(static_cast<float>(best[c])) * scale, limit);
}

constexpr int kMaxIntegerCap = 180;  // 181^2 + 180^2 < 65536, and 181 fits 8 bits

}  // namespace

namespace {

// Vertical distance (in cells, capped at far) to the nearest seed in the column: a
// top-down and a bottom-up sweep, each streaming whole rows of 8-bit values.
PREDMAP_SIMD_CLONES_AVX2
void verticalPass8(const std::uint8_t* seeds, int rows, int cols, std::uint8_t far,
                   std::uint8_t* v) {
  // Branch-free (a seed masks the value to 0), so that GCC vectorizes the byte loops.
  for (int c = 0; c < cols; ++c) v[c] = far & static_cast<std::uint8_t>(-(seeds[c] == 0));
  for (int r = 1; r < rows; ++r) {
    // Distinct rows: __restrict lets the byte loops vectorize (char pointers alias all).
    const std::uint8_t* __restrict s = seeds + static_cast<std::size_t>(r) * cols;
    std::uint8_t* __restrict row = v + static_cast<std::size_t>(r) * cols;
    const std::uint8_t* __restrict up = row - cols;
    for (int c = 0; c < cols; ++c) {
      const std::uint8_t next = std::min<std::uint8_t>(static_cast<std::uint8_t>(up[c] + 1), far);
      row[c] = next & static_cast<std::uint8_t>(-(s[c] == 0));
    }
  }
  for (int r = rows - 2; r >= 0; --r) {
    std::uint8_t* __restrict row = v + static_cast<std::size_t>(r) * cols;
    const std::uint8_t* __restrict down = row + cols;
    for (int c = 0; c < cols; ++c)
      row[c] = std::min<std::uint8_t>(row[c], static_cast<std::uint8_t>(down[c] + 1));
  }
}

// The smallest value of a row (a vectorizable reduction, unlike std::min_element).
PREDMAP_SIMD_CLONES_AVX2
std::uint8_t rowMin(const std::uint8_t* v, int cols) {
  std::uint8_t m = 255;
  for (int c = 0; c < cols; ++c) m = std::min(m, v[c]);
  return m;
}

}  // namespace

void EdgeDistance::compute(const std::uint8_t* seeds, int rows, int cols, int cap_cells,
                           float* out) {
  computeScaled(seeds, rows, cols, cap_cells, 1.f, static_cast<float>(cap_cells), out);
}

void EdgeDistance::computeScaled(const std::uint8_t* seeds, int rows, int cols, int cap_cells,
                                 float scale, float limit, float* out) {
  if (cap_cells < 0)
    detail::throwInvalid("EdgeDistance::compute", "cap_cells", cap_cells, "must be >= 0");
  if (rows <= 0 || cols <= 0) return;
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  const float cap_f = static_cast<float>(cap_cells);
  if (cap_cells <= kMaxIntegerCap) {
    // Integers throughout: 8-bit vertical distances, 16-bit squared sums.
    const auto far = static_cast<std::uint8_t>(cap_cells + 1);
    v8_.resize(n);
    verticalPass8(seeds, rows, cols, far, v8_.data());
    padded16_.assign(static_cast<std::size_t>(cols) + 2 * cap_cells,
                     static_cast<std::uint16_t>(far * far));
    best16_.resize(cols);
    for (int r = 0; r < rows; ++r) {
      const std::uint8_t* v = v8_.data() + static_cast<std::size_t>(r) * cols;
      float* o = out + static_cast<std::size_t>(r) * cols;
      if (rowMin(v, cols) >= far) {  // no seed within cap rows (most of an open floor)
        std::fill(o, o + cols, std::min(cap_f * scale, limit));
        continue;
      }
      std::uint16_t* p = padded16_.data() + cap_cells;
      for (int c = 0; c < cols; ++c) p[c] = static_cast<std::uint16_t>(v[c] * v[c]);
      rowPass16(padded16_.data(), cols, cap_cells, scale, limit, o, best16_.data());
    }
    return;
  }
  // Large caps: the same in floats.
  const float far = static_cast<float>(cap_cells + 1);
  vsq_.resize(n);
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
    float* o = out + static_cast<std::size_t>(r) * cols;
    rowPass(padded_.data(), cols, cap_cells, o);
    for (int c = 0; c < cols; ++c) o[c] = std::min(o[c] * scale, limit);
  }
}

void EdgeDistance::compute(const LabelGrid& labels, float radius, DistanceGrid& out) {
  if (!(radius >= 0.f) || !std::isfinite(radius))
    detail::throwInvalid("EdgeDistance::compute", "radius", radius, "must be finite and >= 0");
  const float res = labels.geometry().resolution();
  edges(labels, edges_);
  if (out.geometry() != labels.geometry() || out.size() != labels.size())
    out.reset(labels.geometry(), 0.f);
  const double cap_cells = std::ceil(static_cast<double>(radius) / res);
  if (cap_cells > kMaxCapCells) {  // also keeps the cast below defined
    std::ostringstream s;
    s << "EdgeDistance::compute: radius = " << radius << " m is " << cap_cells
      << " cells at resolution " << res << " m; at most " << kMaxCapCells;
    throw Error(s.str());
  }
  const int cap = static_cast<int>(cap_cells);
  computeScaled(edges_.data().data(), labels.rows(), labels.cols(), cap, res, radius,
                out.data().data());
}

}  // namespace predmap
