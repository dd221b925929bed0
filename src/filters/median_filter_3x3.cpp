#include <predmap/filters/median_filter_3x3.h>

#include <algorithm>
#include <cmath>

namespace predmap {

namespace {
inline void sort2(float& a, float& b) {
  const float lo = std::min(a, b);
  b = std::max(a, b);
  a = lo;
}
inline float med3(float a, float b, float c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}
}  // namespace

float MedianFilter3x3::windowMedian(const HeightGrid& in, int r, int c) {
  const float centre = in(r, c);
  if (std::isnan(centre)) return centre;
  float v[9];
  int n = 0;
  for (int dr = -1; dr <= 1; ++dr) {
    const int rr = r + dr;
    if (rr < 0 || rr >= in.rows()) continue;
    for (int dc = -1; dc <= 1; ++dc) {
      const int cc = c + dc;
      if (cc < 0 || cc >= in.cols()) continue;
      const float h = in(rr, cc);
      if (!std::isnan(h)) v[n++] = h;
    }
  }
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

void MedianFilter3x3::filterRow(const HeightGrid& in, int r, float* out) {
  const int cols = in.cols();
  const bool border_row = r == 0 || r == in.rows() - 1;
  if (border_row || cols < 3) {
    for (int c = 0; c < cols; ++c) out[c] = windowMedian(in, r, c);
    return;
  }
  const float* up = in.row(r - 1);
  const float* md = in.row(r);
  const float* dn = in.row(r + 1);
  float* lo = lo_.data();
  float* mi = mid_.data();
  float* hi = hi_.data();
  unsigned char* bad = col_unknown_.data();
  // Sort every column triple once; each is shared by three windows.
  for (int c = 0; c < cols; ++c) {
    float a = up[c], b = md[c], d = dn[c];
    sort2(a, b);
    sort2(b, d);
    sort2(a, b);
    lo[c] = a;
    mi[c] = b;
    hi[c] = d;
    bad[c] = std::isnan(up[c]) | std::isnan(md[c]) | std::isnan(dn[c]);
  }
  for (int c = 1; c < cols - 1; ++c) {
    const float mx = std::max(std::max(lo[c - 1], lo[c]), lo[c + 1]);
    const float mn = std::min(std::min(hi[c - 1], hi[c]), hi[c + 1]);
    out[c] = med3(mx, med3(mi[c - 1], mi[c], mi[c + 1]), mn);
  }
  // Windows with unknown cells and the two border columns take the scalar path.
  out[0] = windowMedian(in, r, 0);
  out[cols - 1] = windowMedian(in, r, cols - 1);
  for (int c = 1; c < cols - 1; ++c)
    if (bad[c - 1] | bad[c] | bad[c + 1]) out[c] = windowMedian(in, r, c);
}

void MedianFilter3x3::filter(const HeightGrid& in, HeightGrid& out) {
  const HeightGrid* src = &in;
  if (&in == &out) {
    copy_ = in;
    src = &copy_;
  }
  const std::size_t cols = static_cast<std::size_t>(src->cols());
  lo_.resize(cols);
  mid_.resize(cols);
  hi_.resize(cols);
  col_unknown_.resize(cols);
  if (out.geometry() != src->geometry() || out.size() != src->size()) out.reset(src->geometry());
  for (int r = 0; r < src->rows(); ++r) filterRow(*src, r, out.row(r));
}

}  // namespace predmap
