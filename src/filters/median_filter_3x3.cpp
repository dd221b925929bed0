#include <predmap/common/simd.h>
#include <predmap/filters/median_filter_3x3.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace predmap {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

inline void sort2(float& a, float& b) {
  const float lo = std::min(a, b);
  b = std::max(a, b);
  a = lo;
}
inline float med3(float a, float b, float c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

// The 19 compare-exchanges of the median-of-9 network (Paeth), applied by exchange(a, b)
// to values a and b of nine; the median ends in value 4.
template <typename Exchange>
inline void median9Network(Exchange&& exchange) {
  exchange(1, 2), exchange(4, 5), exchange(7, 8), exchange(0, 1), exchange(3, 4);
  exchange(6, 7), exchange(1, 2), exchange(4, 5), exchange(7, 8), exchange(0, 3);
  exchange(5, 8), exchange(4, 7), exchange(3, 6), exchange(1, 4), exchange(2, 5);
  exchange(4, 7), exchange(4, 2), exchange(6, 4), exchange(4, 2);
}

// Sorts every column triple of rows up/md/dn once (each is shared by three windows) and
// counts its unknown cells.
PREDMAP_SIMD_CLONES
void sortColumns(const float* __restrict up, const float* __restrict md, const float* __restrict dn,
                 float* __restrict lo, float* __restrict mi, float* __restrict hi,
                 int* __restrict unknown, int cols) {
  for (int c = 0; c < cols; ++c) {
    float a = up[c], b = md[c], d = dn[c];
    unknown[c] = (a != a) + (b != b) + (d != d);
    sort2(a, b);
    sort2(b, d);
    sort2(a, b);
    lo[c] = a;
    mi[c] = b;
    hi[c] = d;
  }
}

// The median of each window from its three sorted columns (arrays offset by one: entry c
// is column c - 1). An unknown centre gives NaN; fix[c] flags the windows with a known
// centre and unknown cells, which need the scalar median of their known cells. Returns
// the number of flagged windows.
PREDMAP_SIMD_CLONES
int mergeColumns(const float* __restrict lo, const float* __restrict mi, const float* __restrict hi,
                 const int* __restrict unknown, const float* __restrict md, float* __restrict out,
                 int* __restrict fix, int cols) {
  int flagged = 0;
  for (int c = 0; c < cols; ++c) {
    const float mx = std::max(std::max(lo[c], lo[c + 1]), lo[c + 2]);
    const float mn = std::min(std::min(hi[c], hi[c + 1]), hi[c + 2]);
    const float m = med3(mx, med3(mi[c], mi[c + 1], mi[c + 2]), mn);
    const bool centre_known = md[c] == md[c];
    out[c] = centre_known ? m : md[c];
    fix[c] = centre_known & (unknown[c] + unknown[c + 1] + unknown[c + 2] != 0);
    flagged += fix[c];
  }
  return flagged;
}

// The partial-window rule over a whole row of windows at once, for rows that hold many
// windows with unknown cells (the sparse far floor, where every other row can be empty):
// as in gatherWindow, each window's unknown cells become +inf and -inf alternately, and
// the median-of-9 network then runs on as many windows per instruction as a vector holds,
// not on one gathered window after another. The order in which a window's unknown cells
// get their signs does not matter: ceil(k/2) of them are above and floor(k/2) below all
// known values either way. Interior windows only (columns 1 to cols - 2); only the flagged
// ones are written.
PREDMAP_SIMD_CLONES
void partialRow(const float* __restrict up, const float* __restrict md, const float* __restrict dn,
                const int* __restrict fix, float* __restrict out, int cols) {
  for (int c = 1; c + 1 < cols; ++c) {
    const float cells[9] = {up[c - 1], up[c],     up[c + 1], md[c - 1], md[c],
                            md[c + 1], dn[c - 1], dn[c],     dn[c + 1]};
    float v[9];
    int unknown = 0;
    for (int k = 0; k < 9; ++k) {
      const float h = cells[k];
      const bool known = h == h;
      v[k] = known ? h : ((unknown & 1) ? -kInf : kInf);
      unknown += !known;
    }
    median9Network([&v](int a, int b) { sort2(v[a], v[b]); });
    const float m = v[4];
    out[c] = fix[c] ? m : out[c];
  }
}
}  // namespace

namespace {
constexpr int kLanes = 8;
// A row with more flagged windows than cols / kRowPassShare takes partialRow: a gathered
// window costs about as much as five windows of the row pass (tried from cols / 50 to
// cols / 5 on BM_MedianFilter/200, /400 and BM_MedianFilterDemo: the low end costs the
// benchmark grids up to 45%, the demo's grid gains about the same throughout).
constexpr int kRowPassShare = 5;
using Windows = float[9][kLanes];

// Writes the 3x3 window of (r, c) into lane l. Unknown and outside cells are replaced
// alternately by +inf and -inf (the first by +inf). With k of them, that adds ceil(k/2)
// values above and floor(k/2) below all known ones, so the middle of the 9 is the upper
// median of the 9 - k known values: the partial-window rule, computed by the same network.
void gatherWindow(const HeightGrid& in, int r, int c, Windows& v, int l) {
  const bool interior = r > 0 && r + 1 < in.rows() && c > 0 && c + 1 < in.cols();
  int unknown = 0;
  for (int dr = -1; dr <= 1; ++dr) {
    const int rr = r + dr;
    const float* row = (interior || (rr >= 0 && rr < in.rows())) ? in.row(rr) : nullptr;
    for (int dc = -1; dc <= 1; ++dc) {
      const int cc = c + dc;
      const bool inside = interior || (row && cc >= 0 && cc < in.cols());
      const float h = inside ? row[cc] : std::numeric_limits<float>::quiet_NaN();
      const bool known = h == h;
      v[(dr + 1) * 3 + dc + 1][l] = known ? h : ((unknown & 1) ? -kInf : kInf);
      unknown += !known;
    }
  }
}

// One compare-exchange of the network across all lanes (rows a and b of the windows).
inline void sortLanes(float* __restrict a, float* __restrict b) {
  for (int l = 0; l < kLanes; ++l) {
    const float x = a[l], y = b[l];
    a[l] = std::min(x, y);
    b[l] = std::max(x, y);
  }
}

// The 19-exchange median-of-9 network on kLanes windows at once; the median ends in v[4].
PREDMAP_SIMD_CLONES
void median9(Windows& v) {
  median9Network([&v](int a, int b) { sortLanes(v[a], v[b]); });
}
}  // namespace

float MedianFilter3x3::windowMedian(const HeightGrid& in, int r, int c) {
  if (std::isnan(in(r, c))) return in(r, c);
  Windows v = {};
  gatherWindow(in, r, c, v, 0);
  median9(v);
  return v[4][0];
}

void MedianFilter3x3::fixPartialWindows(const HeightGrid& in, HeightGrid& out) {
  // Batched across the whole grid so that the lanes of the network stay full.
  Windows v = {};
  for (std::size_t start = 0; start < partial_.size(); start += kLanes) {
    const int n = static_cast<int>(std::min<std::size_t>(kLanes, partial_.size() - start));
    for (int l = 0; l < n; ++l)
      gatherWindow(in, partial_[start + l].row, partial_[start + l].col, v, l);
    median9(v);
    for (int l = 0; l < n; ++l) out(partial_[start + l]) = v[4][l];
  }
}

void MedianFilter3x3::prepareBorder(int cols) {
  // Cells beyond the border are virtual: -inf on every third column and +inf elsewhere, so
  // any three consecutive virtual cells hold one -inf and two +inf. A window that reaches
  // past one border (6 real cells) then holds one -inf and two +inf extra, and the median
  // of its 9 values is the upper median of the 6 real ones; a corner window (4 real cells)
  // holds two -inf and three +inf, giving the upper median of its 4. That is the
  // partial-window rule, without a scalar path for the border. The phase k is chosen so
  // that both corners see exactly one -inf among their two virtual row cells.
  const int k = (cols % 3 == 0) ? 1 : 0;
  border_row_.resize(static_cast<std::size_t>(cols));
  for (int c = 0; c < cols; ++c) border_row_[c] = (c % 3 == k) ? -kInf : kInf;
  const std::size_t n = static_cast<std::size_t>(cols) + 2;
  lo_.resize(n);
  mid_.resize(n);
  hi_.resize(n);
  unknown_.resize(n);
  fix_.assign(n + 8, 0);  // zero tail: the scan reads whole groups of eight
  // The virtual column left and right of the grid, as a sorted triple: -inf, +inf, +inf.
  for (std::size_t c : {std::size_t{0}, n - 1}) {
    lo_[c] = -kInf;
    mid_[c] = hi_[c] = kInf;
    unknown_[c] = 0;
  }
}

void MedianFilter3x3::filterRow(const HeightGrid& in, int r, float* out) {
  const int cols = in.cols();
  const float* md = in.row(r);
  const float* up = r > 0 ? in.row(r - 1) : border_row_.data();
  const float* dn = r + 1 < in.rows() ? in.row(r + 1) : border_row_.data();
  sortColumns(up, md, dn, lo_.data() + 1, mid_.data() + 1, hi_.data() + 1, unknown_.data() + 1,
              cols);
  const int flagged = mergeColumns(lo_.data(), mid_.data(), hi_.data(), unknown_.data(), md, out,
                                   fix_.data(), cols);
  const int* fix = fix_.data();
  int left = flagged;
  if (flagged > cols / kRowPassShare && r > 0 && r + 1 < in.rows()) {
    partialRow(up, md, dn, fix, out, cols);
    for (const int c : {0, cols - 1})
      if (fix[c]) partial_.emplace_back(r, c);
    return;
  }
  // Skip groups of eight unflagged windows at once: most rows hold a few flagged ones.
  for (int c = 0; left > 0; c += 8) {
    if ((fix[c] | fix[c + 1] | fix[c + 2] | fix[c + 3] | fix[c + 4] | fix[c + 5] | fix[c + 6] |
         fix[c + 7]) == 0)
      continue;
    for (int k = c; k < c + 8; ++k)
      if (fix[k]) {
        partial_.emplace_back(r, k);
        --left;
      }
  }
}

void MedianFilter3x3::filter(const HeightGrid& in, HeightGrid& out) {
  const HeightGrid* src = &in;
  if (&in == &out) {
    copy_ = in;
    src = &copy_;
  }
  if (out.geometry() != src->geometry() || out.size() != src->size()) out.reset(src->geometry());
  const int rows = src->rows(), cols = src->cols();
  if (rows < 2 || cols < 2) {  // the virtual border needs a real neighbour on each side
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) out(r, c) = windowMedian(*src, r, c);
    return;
  }
  prepareBorder(cols);
  partial_.clear();
  for (int r = 0; r < rows; ++r) filterRow(*src, r, out.row(r));
  fixPartialWindows(*src, out);
}

}  // namespace predmap
