#include <predmap/common/error.h>
#include <predmap/filters/hole_filling.h>

#include <cmath>
#include <cstring>

namespace predmap {

void HoleFilling::setParameters(const Parameters& p) {
  if (p.max_gap < 0 || p.max_gap > 64)
    detail::throwInvalid("HoleFilling", "max_gap", p.max_gap, "must be in [0, 64]");
  if (!(p.max_step >= 0.f) || !std::isfinite(p.max_step))
    detail::throwInvalid("HoleFilling", "max_step", p.max_step, "must be finite and >= 0");
  params_ = p;
}

namespace {

// Calls f(c) for every c in [0, n) with flags[c] != 0, skipping zero flags eight at a time
// (bridges are rare: most of a row has none).
template <typename F>
void forEachFlag(const std::uint8_t* flags, int n, F&& f) {
  int c = 0;
  for (; c + 8 <= n; c += 8) {
    std::uint64_t word;
    std::memcpy(&word, flags + c, sizeof word);
    if (word == 0) continue;
    for (int k = 0; k < 8; ++k)
      if (flags[c + k]) f(c + k);
  }
  for (; c < n; ++c)
    if (flags[c]) f(c);
}

}  // namespace

std::size_t HoleFilling::fill(HeightGrid& grid) {
  const int rows = grid.rows(), cols = grid.cols(), max_gap = params_.max_gap;
  const float max_step = params_.max_step;
  if (max_gap == 0 || grid.size() == 0) return 0;
  // span_ per cell: 0 = measured or still unknown, else the span of the bridge that filled it
  // (smaller is better). Only measured cells (known and span 0) are used as bridge ends, so a
  // filled cell never props up another. The per-cell tests are branchless loops over whole
  // rows (they vectorize); only the rare bridge ends are visited one by one.
  span_.assign(grid.size(), 0);
  known_.resize(cols);
  ends_.resize(cols);
  last_row_.assign(cols, -(max_gap + 2));
  // Local restrict pointers: byte stores may alias anything, and without them the compiler
  // reloads every vector's data pointer per cell instead of vectorizing.
  std::uint8_t* __restrict known = known_.data();
  std::uint8_t* __restrict ends = ends_.data();
  int* __restrict last_row = last_row_.data();
  std::size_t filled = 0;
  // Along rows: a bridge ends at a measured cell whose left neighbour is unknown.
  for (int r = 0; r < rows; ++r) {
    float* h = grid.row(r);
    std::uint8_t* sp = span_.data() + static_cast<std::size_t>(r) * cols;
    const float* __restrict hr = h;
    for (int c = 0; c < cols; ++c) known[c] = hr[c] == hr[c];  // not NaN
    ends[0] = 0;
    for (int c = 1; c < cols; ++c) ends[c] = known[c] & (known[c - 1] ^ 1);
    forEachFlag(ends, cols, [&](int c) {
      int last = c - 1;
      while (last >= 0 && !known[last] && c - last - 1 <= max_gap) --last;
      const int gap = c - last - 1;
      if (last < 0 || gap > max_gap || !(std::abs(h[c] - h[last]) <= max_step)) return;
      const float h0 = h[last], step = (h[c] - h0) / (gap + 1);
      for (int k = 1; k <= gap; ++k)
        h[last + k] = h0 + k * step, sp[last + k] = static_cast<std::uint8_t>(gap + 1);
      filled += static_cast<std::size_t>(gap);
    });
  }
  // Along columns, row by row: each column remembers its last measured row; a bridge ends
  // at a measured cell more than one row below it.
  for (int r = 0; r < rows; ++r) {
    const float* __restrict h = grid.row(r);
    const std::uint8_t* __restrict sp = span_.data() + static_cast<std::size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) {
      known[c] = (h[c] == h[c]) & (sp[c] == 0);
      const int gap = r - last_row[c] - 1;
      ends[c] = known[c] & (gap > 0) & (gap <= max_gap);
    }
    forEachFlag(ends, cols, [&](int c) {
      const int last = last_row[c], gap = r - last - 1;
      const float h0 = grid(last, c);
      if (!(std::abs(h[c] - h0) <= max_step)) return;
      const float step = (h[c] - h0) / (gap + 1);
      const auto span = static_cast<std::uint8_t>(gap + 1);
      for (int k = 1; k <= gap; ++k) {
        const std::size_t i = static_cast<std::size_t>(last + k) * cols + c;
        float& cell = grid.data().data()[i];
        const float v = h0 + k * step;
        if (span_[i] == 0)
          cell = v, span_[i] = span, ++filled;
        else if (span < span_[i])
          cell = v, span_[i] = span;
        else if (span == span_[i])
          cell = 0.5f * (cell + v);
      }
    });
    for (int c = 0; c < cols; ++c) last_row[c] = known[c] ? r : last_row[c];
  }
  return filled;
}

}  // namespace predmap
