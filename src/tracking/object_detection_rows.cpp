// ObjectDetection's row kernels for the groups that stand apart (object_detection_detail.h):
// element-wise tests and integer reductions, which the compilers vectorize, for the
// baseline and x86-64-v3 (PREDMAP_SIMD_CLONES_AVX2: the AVX-512 clones measured slower on the
// short rows of an object's box); compiled with -ffp-contract=off.
#include "object_detection_detail.h"

#include <predmap/common/simd.h>

#include <algorithm>

namespace predmap::detail {

namespace {
// All ones where b, else 0 (a mask the reductions below combine without a branch).
inline std::int32_t ones(bool b) { return -static_cast<std::int32_t>(b); }
}  // namespace

namespace {
// memberRow for groups of N segments (a label compared with each of N ids).
template <int N>
inline RowStats memberRowOf(const std::uint32_t* __restrict label, const float* __restrict h,
                            std::uint32_t* __restrict mask, int n,
                            const std::uint32_t* __restrict ids, int c0, const SupportRow& s,
                            float connect) {
  std::uint32_t id_of[N];
  for (int k = 0; k < N; ++k) id_of[k] = ids[k];
  const float bx = s.bx, x0 = s.x0, res = s.res, bz = s.bz, row_term = s.row_term;
  std::int32_t count = 0, column_sum = 0, low_cells = 0, low = INT32_MAX, high = INT32_MIN;
  std::int32_t first = INT32_MAX, last = INT32_MIN;  // of the raised cells
  for (int x = 0; x < n; ++x) {
    const std::uint32_t id = label[x];
    std::int32_t in = 0;
    for (int k = 0; k < N; ++k) in |= ones(id == id_of[k]);
    const std::int32_t column = c0 + x;
    const float c = static_cast<float>(column);
    const float above = h[x] - (bx * (x0 + c * res) + row_term + bz);
    const std::int32_t raised = in & ones(above >= connect), lowered = in & ~raised;
    const std::int32_t key = orderKey(above);
    mask[x] = static_cast<std::uint32_t>((raised & kRaisedCell) | (lowered & kLowCell));
    count -= in;
    low_cells -= lowered;
    column_sum += in & column;
    low = std::min(low, (key & raised) | (INT32_MAX & ~raised));
    high = std::max(high, (key & raised) | (INT32_MIN & ~raised));
    first = std::min(first, (column & raised) | (INT32_MAX & ~raised));
    last = std::max(last, (column & raised) | (INT32_MIN & ~raised));
  }
  std::uint32_t runs = 0;  // raised cells after one that is not
  for (int x = 0; x < n; ++x)
    runs += static_cast<std::uint32_t>(mask[x] == kRaisedCell) & (mask[x - 1] != kRaisedCell);
  RowStats r;
  r.count = static_cast<std::uint32_t>(count),
  r.column_sum = static_cast<std::uint32_t>(column_sum);
  r.low_cells = static_cast<std::uint32_t>(low_cells), r.runs = runs;
  r.first = first, r.last = last, r.low = low, r.high = high;
  return r;
}
}  // namespace

PREDMAP_SIMD_CLONES_AVX2
RowStats memberRow(const std::uint32_t* __restrict label, const float* __restrict h,
                   std::uint32_t* __restrict mask, int n, const std::uint32_t* __restrict ids,
                   int n_ids, int c0, const SupportRow& s, float connect) {
  switch (n_ids) {
    case 1: return memberRowOf<1>(label, h, mask, n, ids, c0, s, connect);
    case 2: return memberRowOf<2>(label, h, mask, n, ids, c0, s, connect);
    case 3:
    case 4: return memberRowOf<4>(label, h, mask, n, ids, c0, s, connect);
    default: return memberRowOf<8>(label, h, mask, n, ids, c0, s, connect);
  }
}

PREDMAP_SIMD_CLONES_AVX2
RowStats ringRow(const std::uint32_t* __restrict label, const float* __restrict h,
                 const std::uint32_t* __restrict up, const std::uint32_t* __restrict mask,
                 const std::uint32_t* __restrict down, std::uint32_t* __restrict ring, int n,
                 std::uint32_t support, int c0, const SupportRow& s) {
  const float bx = s.bx, x0 = s.x0, res = s.res, bz = s.bz, row_term = s.row_term;
  std::int32_t count = 0, column_sum = 0, low_cells = 0, high = INT32_MIN, first = INT32_MAX,
               last = INT32_MIN;
  for (int x = 0; x < n; ++x) {
    const std::int32_t beside = ones(mask[x - 1] == kRaisedCell) |
                                ones(mask[x + 1] == kRaisedCell) | ones(up[x] == kRaisedCell) |
                                ones(down[x] == kRaisedCell);
    const std::int32_t in = ones(mask[x] == kNotFlagged) & ones(label[x] == support) & beside;
    const std::int32_t column = c0 + x;
    const float c = static_cast<float>(column);
    const float above = h[x] - (bx * (x0 + c * res) + row_term + bz);
    const std::int32_t key = orderKey(above);
    ring[x] = static_cast<std::uint32_t>(in & kRingCell);
    count -= in;
    low_cells -= ones(mask[x] == kLowCell) & beside;
    column_sum += in & column;
    high = std::max(high, (key & in) | (INT32_MIN & ~in));
    const std::int32_t any = in | ones(mask[x] != kNotFlagged);
    first = std::min(first, (column & any) | (INT32_MAX & ~any));
    last = std::max(last, (column & any) | (INT32_MIN & ~any));
  }
  RowStats r;
  r.count = static_cast<std::uint32_t>(count),
  r.column_sum = static_cast<std::uint32_t>(column_sum);
  r.low_cells = static_cast<std::uint32_t>(low_cells);
  r.first = first, r.last = last, r.high = high;
  return r;
}

}  // namespace predmap::detail
