#include "object_detection_detail.h"
#include "union_find.h"

#include <predmap/common/error.h>
#include <predmap/tracking/object_detection.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace predmap {

using detail::findRoot;
using detail::reserveFor;

void ObjectDetection::setParameters(const Parameters& p) {
  if (!(p.min_area >= 0.f) || !std::isfinite(p.min_area))
    detail::throwInvalid("ObjectDetection", "min_area", p.min_area, "must be >= 0");
  if (!(p.max_area >= p.min_area) || !std::isfinite(p.max_area))
    detail::throwInvalid("ObjectDetection", "max_area", p.max_area,
                         "must be finite and >= min_area");
  if (!std::isfinite(p.min_rise))
    detail::throwInvalid("ObjectDetection", "min_rise", p.min_rise, "must be finite");
  if (!(p.range_rise >= 0.f) || !std::isfinite(p.range_rise))
    detail::throwInvalid("ObjectDetection", "range_rise", p.range_rise, "must be finite and >= 0");
  if (!(p.split_height >= 0.f) || !std::isfinite(p.split_height))
    detail::throwInvalid("ObjectDetection", "split_height", p.split_height,
                         "must be finite and >= 0");
  if (!(p.step_height >= 0.f) || !std::isfinite(p.step_height))
    detail::throwInvalid("ObjectDetection", "step_height", p.step_height,
                         "must be finite and >= 0");
  if (!(p.valley_depth >= 0.f) || !std::isfinite(p.valley_depth))
    detail::throwInvalid("ObjectDetection", "valley_depth", p.valley_depth,
                         "must be finite and >= 0");
  if (!(p.flat_top_tolerance >= 0.f) || !std::isfinite(p.flat_top_tolerance))
    detail::throwInvalid("ObjectDetection", "flat_top_tolerance", p.flat_top_tolerance,
                         "must be finite and >= 0");
  params_ = p;
}

// Kept out of line: inlined into detect's loop, its accumulators were spilled to the stack,
// and each cell's update then waited for the previous one's store.
[[gnu::noinline]] ObjectDetection::GroupSums ObjectDetection::sumGroup(const Candidate* cand,
                                                                       const float* above,
                                                                       const std::uint32_t* first,
                                                                       const std::uint32_t* last,
                                                                       const float* h) {
  GroupSums s;
  double h_odd = 0.0;  // two chains of additions, each waiting only for its own
  for (const std::uint32_t* it = first; it != last; ++it) {
    const Candidate& c = cand[*it];
    s.r += c.r, s.c += c.c;
    s.top_above = std::max(s.top_above, above[*it]);
    if ((it - first) & 1)
      h_odd += h[c.cell];
    else
      s.h += h[c.cell];
  }
  s.h += h_odd;
  return s;
}

void ObjectDetection::writeCells(const GridGeometry& g, const std::uint32_t* first,
                                 const std::uint32_t* last, const float* h, const GroupSums& sums,
                                 Object& o) const {
  // The centroid's cell, floor(mean + 1/2) in integers: inside the grid by construction.
  const auto count = static_cast<std::uint64_t>(last - first);
  const auto roundedMean = [count](std::uint64_t sum) {
    return static_cast<int>((2 * sum + count) / (2 * count));
  };
  const Index ci(roundedMean(sums.r), roundedMean(sums.c));
  o.cell = ci;
  if (o.cells.capacity() < count) o.cells.reserve(count * 3 / 2);  // headroom
  o.cells.resize(count);
  Object::Cell* out = o.cells.data();
  int lo_r = 0, lo_c = 0, hi_r = 0, hi_c = 0;  // relative to ci
  for (const std::uint32_t* it = first; it != last; ++it, ++out) {
    const Candidate& cand = cand_[*it];
    const int dr = static_cast<int>(cand.r) - ci.row, dc = static_cast<int>(cand.c) - ci.col;
    *out = {dr, dc, h[cand.cell]};
    lo_r = std::min(lo_r, dr), lo_c = std::min(lo_c, dc);
    hi_r = std::max(hi_r, dr), hi_c = std::max(hi_c, dc);
  }
  o.min = g.cellCentre(Index(ci.row + lo_r, ci.col + lo_c));
  o.max = g.cellCentre(Index(ci.row + hi_r, ci.col + hi_c));
}

void ObjectDetection::detect(const HeightGrid& grid, const SegmentationResult& seg, double stamp,
                             std::vector<Object>& objects, const Eigen::Vector3f* sensor_origin,
                             const HeightGrid* raw) {
  // objects keeps its elements' storage from call to call (no allocation per cycle).
  const GridGeometry& g = grid.geometry();
  if (seg.labels.geometry() != g || seg.labels.size() != g.size()) {
    objects.clear();
    throw Error("ObjectDetection::detect: the segmentation's grid is not the height grid's");
  }
  if (raw && (raw->geometry() != g || raw->size() != g.size())) {
    objects.clear();
    throw Error("ObjectDetection::detect: the raw heights' grid is not the height grid's");
  }
  const Segment* support = seg.largestPlanar();
  // The support's height under a point: n.p + d = 0 solved for z.
  Eigen::Vector3f base(0.f, 0.f, 0.f);  // z = base.x x + base.y y + base.z
  if (support)
    base = Eigen::Vector3f(-support->plane[0], -support->plane[1], -support->plane[3]) /
           support->plane[2];
  cell_area_ = g.resolution() * g.resolution();
  raw_ = (raw ? *raw : grid).data().data();
  mergeTouchingSegments(seg, support, base);
  selectIsolatedGroups(grid, seg, base, support ? support->id : 0u);
  markCandidates(grid, seg, base);
  linkRaisedCells(seg, support ? support->id : 0u);
  addRingCandidates(grid, base);
  connectRaisedCells();
  mergeFringeParts();
  groupCells();
  raw_ = nullptr;

  // The cell-level groups and the isolated ones, each list in the order of its groups' first
  // cells' k (segment, place in it), merged: the objects come in that order, as if every
  // group had taken the cell-level passes, each written in place (its storage stays in its
  // slot from frame to frame).
  const float* h = grid.data().data();
  std::size_t found = 0;  // objects[0, found) hold this frame's objects; the rest is reused storage
  const std::size_t groups = group_begin_.empty() ? 0 : group_begin_.size() - 1;
  const auto groupKey = [&](std::size_t k) {
    const std::uint32_t first = order_[group_begin_[k]], id = cand_[first].segment;
    return static_cast<std::uint64_t>(id) << 32 | (first - seg_first_[id]);
  };
  const auto isolatedKey = [&](const Isolated& iso) {
    return static_cast<std::uint64_t>(iso_segments_[iso.segments_begin]) << 32;
  };
  std::size_t k = 0, i = 0;
  while (k < groups || i < isolated_.size()) {
    if (i < isolated_.size() && (k == groups || isolatedKey(isolated_[i]) < groupKey(k)))
      emitIsolated(g, h, isolated_[i++], stamp, sensor_origin, objects, found);
    else
      emitGroup(g, h, k++, stamp, sensor_origin, objects, found);
  }
  objects.resize(found);
}

namespace {
// objects[found], for the next object (made if need be, its storage kept otherwise).
Object& nextObject(std::vector<Object>& objects, std::size_t& found, double stamp) {
  if (found == objects.size()) objects.emplace_back();
  Object& o = objects[found++];
  o.stamp = stamp;
  o.segments.clear();
  reserveFor(o.segments, 8);
  return o;
}
}  // namespace

void ObjectDetection::emitGroup(const GridGeometry& g, const float* h, std::size_t k, double stamp,
                                const Eigen::Vector3f* sensor_origin, std::vector<Object>& objects,
                                std::size_t& found) {
  const std::uint32_t* first = order_.data() + group_begin_[k];
  const std::uint32_t* last = order_.data() + group_begin_[k + 1];
  const std::size_t count = static_cast<std::size_t>(last - first);
  const float area = count * cell_area_;
  if (count == 0 || area < params_.min_area || area > params_.max_area) return;
  // One pass over the group's cells for the sums (rows and columns in integers) and the
  // height above the support; a second one writes the cells relative to the centroid's
  // cell and finds the bounds.
  const GroupSums sums = sumGroup(cand_.data(), above_.data(), first, last, h);
  Eigen::Vector3f centroid;
  if (!keepGroup(g, count, sums, sensor_origin, centroid)) return;
  Object& o = nextObject(objects, found, stamp);
  std::uint32_t last_id = kNone;
  for (const std::uint32_t* it = first; it != last; ++it) {
    const std::uint32_t id = cand_[*it].segment;
    if (id != last_id && std::find(o.segments.begin(), o.segments.end(), id) == o.segments.end())
      o.segments.push_back(id);
    last_id = id;
  }
  std::sort(o.segments.begin(), o.segments.end());
  o.area = area;
  o.centroid = centroid;
  o.height = sums.top_above;
  writeCells(g, first, last, h, sums, o);
  describeTop(g, params_.flat_top_tolerance, o);
}

void ObjectDetection::emitIsolated(const GridGeometry& g, const float* h, Isolated& iso,
                                   double stamp, const Eigen::Vector3f* sensor_origin,
                                   std::vector<Object>& objects, std::size_t& found) {
  const std::size_t count = iso.count;
  const float area = count * cell_area_;
  if (area < params_.min_area || area > params_.max_area || iso.sums.top_above < params_.min_rise)
    return;
  // Written first: the heights' sum (the centroid's height, which the range rise needs)
  // comes with the cells; a group that then fails gives its place back.
  Object& o = nextObject(objects, found, stamp);
  iso.sums.h = writeIsolatedCells(g, h, iso, o);
  Eigen::Vector3f centroid;
  if (!keepGroup(g, count, iso.sums, sensor_origin, centroid)) {
    --found;
    return;
  }
  o.segments.assign(iso_segments_.begin() + iso.segments_begin,
                    iso_segments_.begin() + iso.segments_end);
  o.area = area;
  o.centroid = centroid;
  o.height = iso.sums.top_above;
  describeTop(g, params_.flat_top_tolerance, o);
}

bool ObjectDetection::keepGroup(const GridGeometry& g, std::size_t count, const GroupSums& sums,
                                const Eigen::Vector3f* sensor_origin,
                                Eigen::Vector3f& centroid) const {
  if (sums.top_above < params_.min_rise) return false;
  const double inv = 1.0 / static_cast<double>(count);
  const double res = g.resolution();
  centroid = Eigen::Vector3f(
      static_cast<float>(g.origin().x() + (static_cast<double>(sums.c) * inv + 0.5) * res),
      static_cast<float>(g.origin().y() + (static_cast<double>(sums.r) * inv + 0.5) * res),
      static_cast<float>(sums.h * inv));
  // Within the depth noise at its range?
  return !(sensor_origin &&
           sums.top_above < params_.range_rise * (centroid - *sensor_origin).squaredNorm());
}

bool ObjectDetection::isKept(const Segment& s) {
  // Touching candidate segments larger together than max_area are floor or wall (a
  // striped far floor, a wall's fringe), not objects: none of their cells is a candidate.
  return seg_parent_[s.id] != kNone &&
         group_cells_[findRoot(seg_parent_, s.id)] * cell_area_ <= params_.max_area;
}

bool ObjectDetection::isFloorPiece(const Segment& s, const Segment* support,
                                   const Eigen::Vector3f& base) const {
  if (!support || s.cls != CellClass::Planar || !s.plane.allFinite()) return false;
  const Eigen::Vector3f& p = s.centroid;
  const float above = p.z() - (base.x() * p.x() + base.y() * p.y() + base.z());
  constexpr float kCosMaxTilt = 0.98481f;  // cos 10 degrees
  return std::abs(above) < params_.min_rise &&
         std::abs(s.plane.head<3>().dot(support->plane.head<3>())) >= kCosMaxTilt;
}

void ObjectDetection::mergeTouchingSegments(const SegmentationResult& seg, const Segment* support,
                                            const Eigen::Vector3f& base) {
  const GridGeometry& g = seg.labels.geometry();
  auto candidate = [&](std::uint32_t id) {
    if (id == 0 || (support && id == support->id)) return false;
    const Segment& s = seg.segments[id - 1];
    return s.area < params_.max_area && !isFloorPiece(s, support, base);
  };
  const std::size_t n = seg.segments.size() + 1;
  for (auto* v : {&seg_parent_, &group_cells_, &principal_}) reserveFor(*v, n);
  for (auto* v : {&group_low_, &group_high_}) reserveFor(*v, n);
  seg_parent_.resize(n);
  group_cells_.assign(n, 0u);
  // Candidacy is decided once per segment; afterwards seg_parent_[id] != kNone says it.
  for (std::uint32_t i = 0; i < n; ++i) seg_parent_[i] = candidate(i) ? i : kNone;
  const auto isCandidate = [&](std::uint32_t id) { return seg_parent_[id] != kNone; };
  // Only the candidates' own cells are visited (not the whole grid): looking right and
  // down from every candidate cell finds every pair of touching candidates.
  const std::uint32_t* l = seg.labels.data().data();
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols()),
                      rows = static_cast<std::uint32_t>(g.rows());
  const auto join = [&](std::uint32_t a, std::uint32_t b) {
    if (b != a && isCandidate(b)) seg_parent_[findRoot(seg_parent_, a)] = findRoot(seg_parent_, b);
  };
  const detail::RowOfOffset rowOf(cols, static_cast<std::uint64_t>(rows) * cols);
  for (const Segment& s : seg.segments) {
    if (!isCandidate(s.id)) continue;
    // A segment's cells come in the order its region grew: the row changes from one cell to
    // the next, so each has its row found anew.
    for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
      const std::uint32_t i = *it, r = rowOf(i);
      if (i - r * cols + 1 < cols) join(s.id, l[i + 1]);
      if (r + 1 < rows) join(s.id, l[i + cols]);
    }
  }
  for (const Segment& s : seg.segments)
    if (isCandidate(s.id))
      group_cells_[findRoot(seg_parent_, s.id)] += static_cast<std::uint32_t>(s.cell_count);
}

void ObjectDetection::reserveCandidates(std::size_t n) {
  for (auto* v : {&parent_, &queue_, &part_cells_, &roots_, &group_of_, &cand_group_, &order_,
                  &group_begin_, &fill_})
    reserveFor(*v, n + 1);
  reserveFor(cand_, n);
  reserveFor(above_, n);
  reserveFor(part_top_, n);
  reserveFor(part_low_, n);
  reserveFor(stepped_, n);
  reserveFor(steps_, 2 * n);  // each raised cell looks at two neighbours
  reserveFor(by_height_, n);
}

void ObjectDetection::markCandidates(const HeightGrid& grid, const SegmentationResult& seg,
                                     const Eigen::Vector3f& base) {
  const GridGeometry& g = grid.geometry();
  prepareSlots(g);
  const float connect = 0.5f * params_.min_rise;
  const detail::SupportHeight support_height(g, base);
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols());
  const detail::RowOfOffset rowOf(cols, static_cast<std::uint64_t>(g.rows()) * cols);
  const float* h = grid.data().data();
  // The isolated groups took their cells already.
  auto kept = [&](const Segment& s) { return iso_of_[s.id] == kNone && isKept(s); };
  std::size_t count = 0, all = 0;
  for (const Segment& s : seg.segments) {
    count += kept(s) ? s.cell_count : 0;
    all += isKept(s) ? s.cell_count : 0;
  }
  // Sized first and written field by field: push_back of a braced Candidate built it on
  // the stack in pieces and read it back whole, a store-forwarding stall per cell. Reserved
  // for every kept cell, the isolated groups' too: a group that stops standing apart (or
  // whose shape stops qualifying) comes back to these passes, and a warm cycle must not
  // allocate for it.
  reserveCandidates(all);
  reserveFor(bin_start_, 512);                           // 1 cm bins: up to 5 m above the support
  reserveFor(ring_, 4 * static_cast<std::size_t>(all));  // each cell has 4 neighbours
  cand_.resize(count);
  above_.resize(count);
  parent_.resize(count);
  std::uint32_t k = 0;
  // Each segment group's range of raised heights: splitAtSaddles has work only where one
  // spans valley_depth.
  group_low_.assign(seg_parent_.size(), INFINITY);
  group_high_.assign(seg_parent_.size(), -INFINITY);
  // Locals, not members: the stores below might alias a member, which would then be read
  // again for every cell (so is support_height).
  const std::uint32_t pcols = slot_cols_;
  std::uint32_t* slot = slot_.data();
  Candidate* cand = cand_.data();
  float* above_k = above_.data();
  std::uint32_t* parent = parent_.data();
  reserveFor(seg_first_, seg_parent_.size());
  seg_first_.resize(seg_parent_.size());
  for (const Segment& s : seg.segments) {
    if (!kept(s)) continue;
    seg_first_[s.id] = k;
    float low = INFINITY, high = -INFINITY;
    const bool planar = s.cls == CellClass::Planar;
    for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it, ++k) {
      const std::uint32_t i = *it, r = rowOf(i), c = i - r * cols;  // cells in growth order
      const float above = support_height.above(h[i], static_cast<float>(r), static_cast<float>(c));
      const bool raised = above >= connect;
      low = std::min(low, raised ? above : INFINITY);
      high = std::max(high, above);
      const std::uint32_t p = (r + 1) * pcols + c + 1;
      slot[p] = raised ? k | kRaised : k;
      Candidate& ck = cand[k];
      ck.cell = i;
      ck.p = p;
      ck.r = r;
      ck.c = c;
      ck.segment = s.id;
      ck.raised = raised;
      ck.planar = planar;
      above_k[k] = above;
      parent[k] = raised ? k : kNone;  // low cells are placed later
    }
    const std::uint32_t root = findRoot(seg_parent_, s.id);
    group_low_[root] = std::min(group_low_[root], low);
    group_high_[root] = std::max(group_high_[root], high);
  }
  may_split_ = false;
  for (std::size_t id = 0; id < group_low_.size(); ++id)
    may_split_ = may_split_ || group_high_[id] - group_low_[id] >= params_.valley_depth;
}

void ObjectDetection::prepareSlots(const GridGeometry& g) {
  const auto rows = static_cast<std::uint32_t>(g.rows()) + 2,
             cols = static_cast<std::uint32_t>(g.cols()) + 2;
  if (rows == slot_rows_ && cols == slot_cols_) return;
  if (static_cast<std::uint64_t>(rows) * cols >= kBorder)
    throw Error("ObjectDetection::detect: the grid has too many cells for a candidate index");
  slot_.assign(static_cast<std::size_t>(rows) * cols, kEmpty);
  for (std::uint32_t c = 0; c < cols; ++c) slot_[c] = slot_[(rows - 1) * cols + c] = kBorder;
  for (std::uint32_t r = 0; r < rows; ++r) slot_[r * cols] = slot_[r * cols + cols - 1] = kBorder;
  slot_rows_ = rows, slot_cols_ = cols;
}

void ObjectDetection::addRingCandidates(const HeightGrid& grid, const Eigen::Vector3f& base) {
  const GridGeometry& g = grid.geometry();
  const auto count = static_cast<std::uint32_t>(cand_.size());
  if (ring_.empty()) return;
  const std::size_t total = count + ring_.size();
  reserveCandidates(total);
  cand_.resize(total);
  above_.resize(total);
  parent_.resize(total, kNone);  // low cells, placed by connectRaisedCells
  const float* h = grid.data().data();
  const detail::SupportHeight support_height(g, base);
  for (std::size_t n = 0; n < ring_.size(); ++n) {
    const RingCell& ring = ring_[n];
    const std::uint32_t i = ring.cell, r = ring.r, c = ring.c;
    Candidate& cand = cand_[count + n];
    cand.cell = i;
    cand.p = ring.p;
    cand.r = r;
    cand.c = c;
    cand.segment = ring.segment;  // the raised neighbour's: the support is no candidate
    above_[count + n] = support_height.above(h[i], static_cast<float>(r), static_cast<float>(c));
    cand.raised = false;
    cand.planar = true;
  }
}

void ObjectDetection::groupCells() {
  // A counting sort by root, groups in the order of their first listed cell (sorting the
  // cells cost more than the rest of the detection). No allocation once warm. Counts and
  // slots are kept in registers over runs of one group (a part's cells mostly come in a
  // row): a read-modify-write per cell of the same counter waits for the previous one.
  const std::uint32_t n = static_cast<std::uint32_t>(cand_.size());
  group_of_.assign(n, kNone);
  cand_group_.resize(n);
  group_begin_.clear();  // first the counts, then the starts
  std::uint32_t run_group = kNone, run_cells = 0;
  const auto flushCount = [&] {
    if (run_group != kNone) group_begin_[run_group] += run_cells;
  };
  for (std::uint32_t k = 0; k < n; ++k) {
    if (parent_[k] == kNone) {
      cand_group_[k] = kNone;
      continue;
    }
    const std::uint32_t root = parent_[parent_[k]];  // a fringe part's root points at its principal
    std::uint32_t& group = group_of_[root];
    if (group == kNone) {
      group = static_cast<std::uint32_t>(group_begin_.size());
      group_begin_.push_back(0u);
    }
    if (group != run_group) {
      flushCount();
      run_group = group, run_cells = 0;
    }
    ++run_cells;
    cand_group_[k] = group;
  }
  flushCount();
  std::uint32_t total = 0;
  for (std::uint32_t& c : group_begin_) total += std::exchange(c, total);
  group_begin_.push_back(total);
  order_.resize(total);
  fill_.assign(group_begin_.begin(), group_begin_.end() - 1);
  run_group = kNone;
  std::uint32_t next = 0;  // the run's next slot in order_
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t group = cand_group_[k];
    if (group == kNone) continue;
    if (group != run_group) {
      if (run_group != kNone) fill_[run_group] = next;
      run_group = group, next = fill_[group];
    }
    order_[next++] = k;
  }
  for (const Candidate& c : cand_) slot_[c.p] = kEmpty;  // the grid-sized table is clean again
}

}  // namespace predmap
