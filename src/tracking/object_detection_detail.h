#pragma once
// Internal to ObjectDetection's sources: what its passes share (buffers that grow with
// headroom, the support's height, a cell's row), and the branch-free row kernels of the
// shortcut for groups that stand apart (object_detection_isolated.cpp), compiled in
// object_detection_rows.cpp for the baseline and x86-64-v3, without FMA contraction, so
// that every clone computes the heights above the support that the cell-level passes do,
// to the bit.

#include <predmap/grid/grid_geometry.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace predmap::detail {

/// Grows a buffer to hold n with headroom, so that a scene whose objects' cell count
/// wobbles from frame to frame stops allocating after the first frames.
template <typename T>
void reserveFor(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n * 3 / 2 + 64);
}

/// A float as an int32 whose order is the float's (for any floats but NaN): minima and maxima
/// of heights as integer reductions, which the compilers vectorize (float ones they do not,
/// since they may not reorder a comparison with a NaN).
inline std::int32_t orderKey(float f) {
  std::int32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b ^ ((b >> 31) & 0x7fffffff);
}
inline float fromOrderKey(std::int32_t k) {
  const std::int32_t b = k ^ ((k >> 31) & 0x7fffffff);
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

/// The support's height z = bx x + by y + bz at cell centres x = x0 + c res, as a row's
/// kernel needs it: row_term = by (y0 + r res) of the row (ObjectDetection::SupportHeight).
struct SupportRow {
  float bx, x0, res, bz, row_term;
};

/// The row of a cell offset i = r cols + c, by a multiplication and a shift instead of a
/// division (the cells of a segment come in the order its region grew, so each is divided):
/// floor(i m / 2^s) with s = kOffsetBits + ceil(log2 cols) and m = ceil(2^s / cols) is
/// floor(i / cols) for every i < 2^kOffsetBits (m cols - 2^s < cols <= 2^(s - kOffsetBits)),
/// and i m < 2^55 fits. A grid of more cells divides.
class RowOfOffset {
public:
  static constexpr int kOffsetBits = 27;
  RowOfOffset(std::uint32_t cols, std::uint64_t cells) : cols_(cols), divide_(cells > kMaxCells) {
    int log2_cols = 0;
    while ((std::uint64_t{1} << log2_cols) < cols) ++log2_cols;
    shift_ = kOffsetBits + log2_cols;
    multiplier_ = ((std::uint64_t{1} << shift_) + cols - 1) / cols;
  }
  std::uint32_t operator()(std::uint32_t i) const {
    if (divide_) return i / cols_;
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(i) * multiplier_) >> shift_);
  }

private:
  static constexpr std::uint64_t kMaxCells = std::uint64_t{1} << kOffsetBits;
  std::uint32_t cols_;
  bool divide_;
  int shift_ = 0;
  std::uint64_t multiplier_ = 0;
};

/// The support's plane z = bx x + by y + bz over the grid's cell centres (x0 + c res,
/// y0 + r res), copied into each pass (no store of the pass can alias it): one expression
/// for every pass of ObjectDetection, so that they agree to the bit on which cells are raised.
struct SupportHeight {
  float bx, by, bz, x0, y0, res;
  SupportHeight(const GridGeometry& g, const Eigen::Vector3f& base)
      : bx(base.x()),
        by(base.y()),
        bz(base.z()),
        x0(g.origin().x() + 0.5f * g.resolution()),
        y0(g.origin().y() + 0.5f * g.resolution()),
        res(g.resolution()) {}
  /// Height h of the cell in row r and column c above the support.
  float above(float h, float r, float c) const {
    return h - (bx * (x0 + c * res) + by * (y0 + r * res) + bz);
  }
  /// What a row kernel needs for row r: the same sums, term by term.
  SupportRow row(float r) const { return {bx, x0, res, bz, by * (y0 + r * res)}; }
};

/// A row kernel's flags: a cell of the group, raised (at least min_rise / 2 above the
/// support) or low; a cell of the support beside a raised one.
enum : std::uint32_t { kNotFlagged = 0, kRaisedCell = 1, kLowCell = 2, kRingCell = 1 };

/// What a row kernel found among the cells it flagged: how many and the sum of their columns.
/// memberRow: also how many are low, and of the raised ones the runs they form, the span of
/// their columns (first, last: INT32_MAX and INT32_MIN for none) and the order keys of their
/// least and greatest heights above the support (the same for none; a NaN is no raised
/// cell). ringRow: also the span of the columns of the ring's and the group's cells, the
/// greatest key among the ring's (high) and how many of the row's low cells have a raised
/// neighbour (low_cells).
struct RowStats {
  std::uint32_t count = 0, column_sum = 0, low_cells = 0, runs = 0;
  std::int32_t first = INT32_MAX, last = INT32_MIN;
  std::int32_t low = INT32_MAX, high = INT32_MIN;
};

/// Flags (mask: kRaisedCell or kLowCell) the cells c0 + x (x < n) of a row whose label is one
/// of ids[0, n_ids) (n_ids <= 8; ids holds 8, the unused ones repeating a used one); raised:
/// above >= connect. mask[-1] must be kNotFlagged.
RowStats memberRow(const std::uint32_t* label, const float* h, std::uint32_t* mask, int n,
                   const std::uint32_t* ids, int n_ids, int c0, const SupportRow& s, float connect);

/// Flags (ring = kRingCell) the cells c0 + x (x < n) of a row labelled support that are no
/// member (mask) but beside a raised one (mask's neighbours in the row, up and down: the rows
/// above and below), and counts the low cells beside one; the masks hold one more cell on
/// each side (index -1 and n).
RowStats ringRow(const std::uint32_t* label, const float* h, const std::uint32_t* up,
                 const std::uint32_t* mask, const std::uint32_t* down, std::uint32_t* ring, int n,
                 std::uint32_t support, int c0, const SupportRow& s);

}  // namespace predmap::detail
