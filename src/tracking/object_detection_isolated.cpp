// ObjectDetection's shortcut for a group of touching segments that stands apart from every
// other (Parameters::isolated_shortcut): when its raised cells are one 4-connected piece
// within step_height and valley_depth of each other and each low cell touches a raised one,
// the cell-level passes would make it one part with no step, no saddle and nothing to join it
// to another, and give it its low cells and every support cell beside a raised one: its
// object is read off its bounding box row by row.
#include "object_detection_detail.h"
#include "union_find.h"

#include <predmap/tracking/object_detection.h>

#include <algorithm>
#include <cmath>

namespace predmap {

using detail::findRoot;
using detail::reserveFor;

namespace {
// More groups than this and the pairwise test of their boxes is not worth it: a frame that
// many small segments break into (a noisy far floor) takes the cell-level passes.
constexpr std::size_t kMaxGroups = 64;
// A group's cells and another's may meet through the support's cells between them (a cell
// beside both, or two touching ones) within 3 cells in rows plus columns; beyond that
// nothing of the cell-level passes (a corner join, the search for low cells) reaches across.
constexpr int kApart = 4;
// The mask's margin around a group's box: its ring of support cells and their neighbours.
constexpr int kMargin = 2;
// The row kernels run over whole multiples of kLanes cells (AVX2's 8 lanes of 32 bits) where
// the grid allows, rather than finishing a short row cell by cell: the cells past a row's end
// are none of the group's (its box holds all of them) and beside none of its raised cells,
// and the mask's rows hold kLanes cells more, zeros, on the right for them.
constexpr int kLanes = 8;
int maskWidth(int c0, int c1) { return c1 - c0 + 1 + 2 * kMargin + kLanes; }
// n cells from column c of a grid of cols columns, and past them up to a multiple of kLanes.
int wholeLanes(int n, int c, int cols) {
  return std::min((n + kLanes - 1) / kLanes * kLanes, cols - c);
}
// The index in the masks of cell (r, c) of a group whose mask starts at mask_begin, its box's
// first row r0 and columns c0..c1 (r and c within kMargin of the box: never negative).
std::size_t maskIndex(std::uint32_t mask_begin, int r0, int c0, int c1, int r, int c) {
  return mask_begin + static_cast<std::size_t>(r - r0 + kMargin) * maskWidth(c0, c1) +
         static_cast<std::size_t>(kMargin + c - c0);
}
// The most segments a group may have (detail::memberRow compares each cell's label with
// each of them).
constexpr std::uint32_t kMaxSegments = 8;
}  // namespace

void ObjectDetection::selectIsolatedGroups(const HeightGrid& grid, const SegmentationResult& seg,
                                           const Eigen::Vector3f& base, std::uint32_t support) {
  isolated_.clear();
  iso_segments_.clear();
  iso_mask_.clear();
  iso_ring_.clear();
  iso_spans_.clear();
  const std::size_t n = seg_parent_.size();  // segment ids and 0
  for (auto* v : {&iso_of_, &iso_segments_, &near_}) reserveFor(*v, n);
  reserveFor(isolated_, n);
  iso_of_.assign(n, kNone);
  if (!params_.isolated_shortcut) return;
  // The kept groups' boxes, in the order of their least segment (iso_of_ per root first).
  for (const Segment& s : seg.segments) {
    if (!isKept(s)) continue;
    const std::uint32_t root = findRoot(seg_parent_, s.id);
    std::uint32_t& entry = iso_of_[root];
    if (entry == kNone) {
      if (isolated_.size() == kMaxGroups) {
        isolated_.clear();
        break;
      }
      entry = static_cast<std::uint32_t>(isolated_.size());
      isolated_.push_back({root, s.min_cell.row, s.min_cell.col, s.max_cell.row, s.max_cell.col, 0u,
                           0u, 0u, 0u, 0u, 0, 0, GroupSums{}});
    }
    Isolated& box = isolated_[entry];
    box.r0 = std::min(box.r0, s.min_cell.row), box.c0 = std::min(box.c0, s.min_cell.col);
    box.r1 = std::max(box.r1, s.max_cell.row), box.c1 = std::max(box.c1, s.max_cell.col);
  }
  // Those apart from every other (marked first: the boxes are compared with every group's).
  for (std::size_t a = 0; a < isolated_.size(); ++a) {
    const Isolated& ia = isolated_[a];
    for (std::size_t b = 0; b < isolated_.size(); ++b) {
      const Isolated& ib = isolated_[b];
      const int rows = std::max({0, ib.r0 - ia.r1, ia.r0 - ib.r1});
      const int cols = std::max({0, ib.c0 - ia.c1, ia.c0 - ib.c1});
      if (b != a && rows + cols < kApart) {
        near_.push_back(static_cast<std::uint32_t>(a));
        break;
      }
    }
  }
  for (const std::uint32_t a : near_) isolated_[a].root = kNone;
  near_.clear();
  isolated_.erase(std::remove_if(isolated_.begin(), isolated_.end(),
                                 [](const Isolated& iso) { return iso.root == kNone; }),
                  isolated_.end());
  // Their segments, in id order, each group's together (counted, then placed): iso_of_ per
  // root first, then per segment.
  iso_of_.assign(n, kNone);
  for (std::uint32_t e = 0; e < isolated_.size(); ++e) {
    iso_of_[isolated_[e].root] = e;
    isolated_[e].segments_begin = isolated_[e].segments_end = 0;
  }
  const auto entryOf = [&](const Segment& s) {
    return s.cell_count > 0 && seg_parent_[s.id] != kNone ? iso_of_[findRoot(seg_parent_, s.id)]
                                                          : kNone;
  };
  for (const Segment& s : seg.segments)
    if (const std::uint32_t e = entryOf(s); e != kNone) ++isolated_[e].segments_end;
  for (Isolated& iso : isolated_) {
    iso.segments_begin = static_cast<std::uint32_t>(iso_segments_.size());
    iso_segments_.resize(iso_segments_.size() + iso.segments_end);
    iso.segments_end = iso.segments_begin;  // the next one's place
  }
  for (const Segment& s : seg.segments)
    if (const std::uint32_t e = entryOf(s); e != kNone)
      iso_segments_[isolated_[e].segments_end++] = s.id;
  iso_of_.assign(n, kNone);
  for (std::uint32_t e = 0; e < isolated_.size(); ++e)
    for (std::uint32_t k = isolated_[e].segments_begin; k < isolated_[e].segments_end; ++k)
      iso_of_[iso_segments_[k]] = e;
  // Room for the masks and spans of all of them, whichever qualify (that changes from frame to
  // frame; the room they need much less).
  std::size_t mask_cells = 0, span_rows = 0;
  for (const Isolated& iso : isolated_) {
    const std::size_t rows = static_cast<std::size_t>(iso.r1 - iso.r0) + 1 + 2 * kMargin;
    mask_cells += rows * static_cast<std::size_t>(maskWidth(iso.c0, iso.c1));
    span_rows += rows;
  }
  for (auto* v : {&iso_mask_, &iso_ring_}) reserveFor(*v, mask_cells);
  reserveFor(iso_spans_, span_rows);
  // Those whose cells qualify keep their entry; the others go back to the cell-level passes.
  std::size_t kept = 0;
  for (std::uint32_t e = 0; e < isolated_.size(); ++e) {
    const bool taken = takeIsolatedCells(grid, seg, base, support, e);
    for (std::uint32_t k = isolated_[e].segments_begin; k < isolated_[e].segments_end; ++k)
      iso_of_[iso_segments_[k]] = taken ? static_cast<std::uint32_t>(kept) : kNone;
    if (taken) isolated_[kept++] = isolated_[e];
  }
  isolated_.resize(kept);
}

bool ObjectDetection::takeIsolatedCells(const HeightGrid& grid, const SegmentationResult& seg,
                                        const Eigen::Vector3f& base, std::uint32_t support,
                                        std::uint32_t index) {
  const GridGeometry& g = grid.geometry();
  Isolated& iso = isolated_[index];
  // Its segments' ids, compared with each cell's label (a group is mostly a top and its rim;
  // one of more than eight takes the cell-level passes).
  const std::uint32_t n_seg = iso.segments_end - iso.segments_begin;
  if (n_seg == 0 || n_seg > kMaxSegments) return false;
  std::uint32_t ids[kMaxSegments];
  for (std::uint32_t k = 0; k < kMaxSegments; ++k)
    ids[k] = iso_segments_[iso.segments_begin + std::min(k, n_seg - 1)];
  const auto cols = static_cast<std::size_t>(g.cols());
  const std::uint32_t* l = seg.labels.data().data();
  const float* h = grid.data().data();
  const detail::SupportHeight support_height(g, base);
  // Its mask and ring, over its box with a frame of kMargin, after the other groups'.
  const int w = maskWidth(iso.c0, iso.c1);
  const int box_rows = iso.r1 - iso.r0 + 1, box_cols = iso.c1 - iso.c0 + 1;
  iso.mask_begin = static_cast<std::uint32_t>(iso_mask_.size());
  const std::size_t mask_end =
      iso.mask_begin + static_cast<std::size_t>(w) * (box_rows + 2 * kMargin);
  iso_mask_.resize(mask_end, 0u);
  iso_ring_.resize(mask_end, 0u);
  const auto at = [&](int r, int c) {
    return maskIndex(iso.mask_begin, iso.r0, iso.c0, iso.c1, r, c);
  };
  // Each row's span of its raised cells (the rows above and below its box too: none there).
  reserveFor(raised_span_, static_cast<std::size_t>(box_rows) + 4);
  raised_span_.assign(static_cast<std::size_t>(box_rows) + 4, Span{});
  const auto raisedSpan = [&](int r) -> Span& { return raised_span_[r - iso.r0 + 2]; };
  // The rows' spans of all its cells, for the writing.
  iso.spans_begin = static_cast<std::uint32_t>(iso_spans_.size());
  iso.lo_r = std::max(0, iso.r0 - 1), iso.hi_r = std::min(g.rows() - 1, iso.r1 + 1);
  iso_spans_.resize(iso.spans_begin + static_cast<std::size_t>(iso.hi_r - iso.lo_r + 1));
  const auto span = [&](int r) -> Span& { return iso_spans_[iso.spans_begin + (r - iso.lo_r)]; };
  const float connect = 0.5f * params_.min_rise;
  std::uint64_t sum_r = 0, sum_c = 0, count = 0, low_cells = 0;
  std::int32_t low = INT32_MAX, high = INT32_MIN;
  bool one_run_each = true;  // each row one run, overlapping the previous row's: one piece
  for (int r = iso.r0; r <= iso.r1; ++r) {
    const std::size_t row = static_cast<std::size_t>(r) * cols + iso.c0;
    const detail::RowStats st = detail::memberRow(
        l + row, h + row, iso_mask_.data() + at(r, iso.c0), wholeLanes(box_cols, iso.c0, g.cols()),
        ids, static_cast<int>(n_seg), iso.c0, support_height.row(static_cast<float>(r)), connect);
    sum_r += static_cast<std::uint64_t>(st.count) * r, sum_c += st.column_sum;
    count += st.count, low_cells += st.low_cells;
    low = std::min(low, st.low), high = std::max(high, st.high);
    const Span& above = raisedSpan(r - 1);
    one_run_each = one_run_each && st.runs == 1 &&
                   (r == iso.r0 || (st.first <= above.last && above.first <= st.last));
    raisedSpan(r) = {st.first, st.last};
  }
  // Raised cells, no two a step apart, none tall enough for a saddle, one piece of them.
  const float lowest = detail::fromOrderKey(low), highest = detail::fromOrderKey(high);
  const float range = highest - lowest;
  const auto give_back = [&] {
    iso_mask_.resize(iso.mask_begin);
    iso_ring_.resize(iso.mask_begin);
    iso_spans_.resize(iso.spans_begin);
    return false;
  };
  if (count == low_cells || !(range <= params_.step_height) ||
      (params_.valley_depth > 0.f && !(range < params_.valley_depth)) ||
      !(one_run_each ||
        maskIsOnePiece(iso_mask_.data() + at(iso.r0, iso.c0), static_cast<std::uint32_t>(w),
                       static_cast<std::uint32_t>(box_rows), static_cast<std::uint32_t>(box_cols))))
    return give_back();
  // The support's cells beside the raised ones, row by row within a cell of the raised spans
  // of the row and the rows above and below (and within the grid); the low cells beside a
  // raised one, which the search for low cells gives it at once. A low cell beside none
  // (reached through other low cells, or not at all) takes the cell-level passes.
  // (No support: a label no cell has.)
  const std::uint32_t ring_label = support != 0 ? support : kNone;
  float top_above = highest;  // the low cells lie below every raised one
  std::int32_t ring_high = INT32_MIN;
  std::uint64_t low_beside = 0;
  for (int r = iso.lo_r; r <= iso.hi_r; ++r) {
    const Span &up = raisedSpan(r - 1), &mid = raisedSpan(r), &down = raisedSpan(r + 1);
    const int a = std::max({0, std::min({up.first, mid.first, down.first}) - 1});
    const int b = std::min({g.cols() - 1, std::max({up.last, mid.last, down.last}) + 1});
    if (a > b) continue;
    const std::size_t row = static_cast<std::size_t>(r) * cols + a;
    const std::uint32_t* m = iso_mask_.data() + at(r, a);
    const detail::RowStats st =
        detail::ringRow(l + row, h + row, m - w, m, m + w, iso_ring_.data() + at(r, a),
                        wholeLanes(b - a + 1, a, g.cols()), ring_label, a,
                        support_height.row(static_cast<float>(r)));
    low_beside += st.low_cells;
    span(r) = {st.first, st.last};
    if (st.count == 0) continue;
    sum_r += static_cast<std::uint64_t>(st.count) * r, sum_c += st.column_sum;
    count += st.count;
    ring_high = std::max(ring_high, st.high);
  }
  if (low_beside != low_cells) return give_back();
  if (ring_high != INT32_MIN) top_above = std::max(top_above, detail::fromOrderKey(ring_high));
  iso.count = static_cast<std::uint32_t>(count);
  iso.sums.r = sum_r, iso.sums.c = sum_c, iso.sums.h = 0.0;
  iso.sums.top_above = top_above;
  return true;
}

bool ObjectDetection::maskIsOnePiece(const std::uint32_t* mask, std::uint32_t w, std::uint32_t rows,
                                     std::uint32_t cols) {
  // Runs of each row, joined (union-find) with the runs of the row above that they overlap
  // (a row of n cells holds at most n / 2 + 1 runs).
  for (auto* v : {&run_begin_, &run_end_, &run_parent_})
    reserveFor(*v, static_cast<std::size_t>(rows) * (cols / 2 + 1));
  run_begin_.clear();
  run_end_.clear();
  run_parent_.clear();
  std::size_t pieces = 0, above_begin = 0, above_end = 0;  // the previous row's runs
  for (std::uint32_t y = 0; y < rows; ++y) {
    const std::uint32_t* m = mask + static_cast<std::size_t>(y) * w;
    const std::size_t row_begin = run_begin_.size();
    for (std::uint32_t x = 0; x < cols; ++x) {
      if (m[x] != detail::kRaisedCell || (x > 0 && m[x - 1] == detail::kRaisedCell)) continue;
      std::uint32_t e = x + 1;
      while (e < cols && m[e] == detail::kRaisedCell) ++e;
      const auto run = static_cast<std::uint32_t>(run_begin_.size());
      run_begin_.push_back(x);
      run_end_.push_back(e);
      run_parent_.push_back(run);
      ++pieces;
      for (std::size_t a = above_begin; a < above_end; ++a) {
        if (run_end_[a] <= x || run_begin_[a] >= e) continue;  // no column in common
        const std::uint32_t ra = findRoot(run_parent_, static_cast<std::uint32_t>(a)),
                            rb = findRoot(run_parent_, run);
        if (ra != rb) run_parent_[rb] = ra, --pieces;
      }
    }
    above_begin = row_begin, above_end = run_begin_.size();
  }
  return pieces == 1;
}

double ObjectDetection::writeIsolatedCells(const GridGeometry& g, const float* h,
                                           const Isolated& iso, Object& o) const {
  // As writeCells: the centroid's cell is floor(mean + 1/2) in integers.
  const std::size_t count = iso.count;
  const auto n = static_cast<std::uint64_t>(count);
  const auto roundedMean = [n](std::uint64_t sum) {
    return static_cast<int>((2 * sum + n) / (2 * n));
  };
  const Index ci(roundedMean(iso.sums.r), roundedMean(iso.sums.c));
  o.cell = ci;
  // Each cell of the box and its frame of one written, and kept where flagged (no branch on
  // the edges): one more element, for the last write past the kept ones.
  if (o.cells.capacity() < count + 1) o.cells.reserve(count * 3 / 2 + 1);  // headroom
  o.cells.resize(count + 1);
  Object::Cell* out = o.cells.data();
  const auto cols = static_cast<std::size_t>(g.cols());
  int lo_r = INT32_MAX, hi_r = INT32_MIN, lo_c = INT32_MAX, hi_c = INT32_MIN;  // the bounds
  for (int r = iso.lo_r; r <= iso.hi_r; ++r) {
    const Span& span = iso_spans_[iso.spans_begin + (r - iso.lo_r)];
    if (span.first > span.last) continue;
    lo_r = std::min(lo_r, r), hi_r = std::max(hi_r, r);
    lo_c = std::min(lo_c, span.first), hi_c = std::max(hi_c, span.last);
    const std::size_t at = maskIndex(iso.mask_begin, iso.r0, iso.c0, iso.c1, r, span.first);
    const std::uint32_t* m = iso_mask_.data() + at;
    const std::uint32_t* ring = iso_ring_.data() + at;
    const float* hr = h + static_cast<std::size_t>(r) * cols + span.first;
    const int dr = r - ci.row, dc0 = span.first - ci.col;
    for (int x = 0; x <= span.last - span.first; ++x) {
      *out = {dr, dc0 + x, hr[x]};
      out += (m[x] | ring[x]) != 0;
    }
  }
  o.cells.resize(count);
  o.min = g.cellCentre(Index(std::min(lo_r, ci.row), std::min(lo_c, ci.col)));
  o.max = g.cellCentre(Index(std::max(hi_r, ci.row), std::max(hi_c, ci.col)));
  // The heights' sum in four chains (each add waits only for its own).
  double sum_h[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t k = 0;
  for (; k + 4 <= count; k += 4)
    for (std::size_t j = 0; j < 4; ++j) sum_h[j] += o.cells[k + j].h;
  for (; k < count; ++k) sum_h[0] += o.cells[k].h;
  return (sum_h[0] + sum_h[1]) + (sum_h[2] + sum_h[3]);
}

}  // namespace predmap
