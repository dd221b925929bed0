#include "union_find.h"

#include <predmap/common/error.h>
#include <predmap/tracking/object_detection.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

namespace predmap {

using detail::findRoot;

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

namespace {
// Grows a per-candidate buffer with headroom, so that a scene whose objects' cell count
// wobbles from frame to frame stops allocating after the first frames.
template <typename T>
void reserveFor(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n * 3 / 2 + 64);
}

}  // namespace

void ObjectDetection::detect(const HeightGrid& grid, const SegmentationResult& seg, double stamp,
                             std::vector<Object>& objects, const Eigen::Vector3f* sensor_origin) {
  // objects keeps its elements' storage from call to call (no allocation per cycle).
  const GridGeometry& g = grid.geometry();
  if (seg.labels.geometry() != g || seg.labels.size() != g.size()) {
    objects.clear();
    throw Error("ObjectDetection::detect: the segmentation's grid is not the height grid's");
  }
  const Segment* support = seg.largestPlanar();
  // The support's height under a point: n.p + d = 0 solved for z.
  Eigen::Vector3f base(0.f, 0.f, 0.f);  // z = base.x x + base.y y + base.z
  if (support)
    base = Eigen::Vector3f(-support->plane[0], -support->plane[1], -support->plane[3]) /
           support->plane[2];
  cell_area_ = g.resolution() * g.resolution();
  mergeTouchingSegments(seg, support, base);
  markCandidates(grid, seg, base);
  if (support) addSupportRing(grid, seg, support->id, base);
  connectRaisedCells(g);
  mergeFringeParts();
  groupCells();

  const float cell_area = cell_area_;
  std::size_t found = 0;  // objects[0, found) hold this frame's objects; the rest is reused storage
  for (std::size_t k = 0; k + 1 < group_begin_.size(); ++k) {
    const std::uint32_t* first = order_.data() + group_begin_[k];
    const std::uint32_t* last = order_.data() + group_begin_[k + 1];
    const std::size_t count = static_cast<std::size_t>(last - first);
    const float area = count * cell_area;
    if (count == 0 || area < params_.min_area || area > params_.max_area) continue;
    // One pass over the group's cells: sums, bounds, height above the support, and the
    // cells themselves (made relative to the centroid's cell afterwards).
    scratch_.clear();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    float top_above = -INFINITY;
    Index lo(g.rows(), g.cols()), hi(-1, -1);
    for (const std::uint32_t* it = first; it != last; ++it) {
      const Candidate& cand = cand_[*it];
      const int r = static_cast<int>(cand.r), c = static_cast<int>(cand.c);
      const Position p = g.cellCentre(Index(r, c));
      const float h = grid.data().data()[cand.cell];
      sum += Eigen::Vector3d(p.x(), p.y(), h);
      lo = lo.min(Index(r, c)), hi = hi.max(Index(r, c));
      top_above = std::max(top_above, cand.above);
      scratch_.push_back({r, c, h});
    }
    if (top_above < params_.min_rise) continue;
    const Eigen::Vector3f centroid = (sum / static_cast<double>(count)).cast<float>();
    if (sensor_origin && top_above < params_.range_rise * (centroid - *sensor_origin).squaredNorm())
      continue;  // within the depth noise at its range
    if (found == objects.size()) objects.emplace_back();
    Object& o = objects[found++];
    o.stamp = stamp;
    o.segments.clear();
    reserveFor(o.segments, 8);
    for (const std::uint32_t* it = first; it != last; ++it) {
      const std::uint32_t id = cand_[*it].segment;
      if ((o.segments.empty() || o.segments.back() != id) &&
          std::find(o.segments.begin(), o.segments.end(), id) == o.segments.end())
        o.segments.push_back(id);
    }
    std::sort(o.segments.begin(), o.segments.end());
    o.area = area;
    o.centroid = centroid;
    o.height = top_above;
    o.min = g.cellCentre(lo);
    o.max = g.cellCentre(hi);
    Index ci;
    if (!g.index(o.centroid.head<2>(), ci)) ci = (lo + hi) / 2;
    o.cell = ci;
    if (o.cells.capacity() < scratch_.size()) o.cells.reserve(scratch_.size() * 3 / 2);  // headroom
    o.cells.assign(scratch_.begin(), scratch_.end());
    for (Object::Cell& cell : o.cells) cell.dr -= ci.row, cell.dc -= ci.col;
    describeTop(g, params_.flat_top_tolerance, o);
  }
  objects.resize(found);
}

void describeTop(const GridGeometry& grid, float tolerance, Object& o) {
  if (o.cells.empty()) return;
  // The top's height: about the k-th highest cell (k = 5% of the cells), not the highest,
  // so that a spike of a few noisy cells cannot move the top elsewhere. Found in two
  // passes with a histogram of 1 cm bins below the highest cell, on the stack (nothing is
  // allocated, no sort); cells more than kBins cm below share the last bin.
  constexpr int kBins = 64;
  constexpr float kBin = 0.01f;
  float highest = -INFINITY;
  for (const Object::Cell& cell : o.cells) highest = std::max(highest, cell.h);
  std::array<std::uint32_t, kBins> count{};
  for (const Object::Cell& cell : o.cells)
    ++count[static_cast<std::size_t>(std::min<float>(kBins - 1, (highest - cell.h) / kBin))];
  const std::size_t k = std::max<std::size_t>(1, o.cells.size() / 20);
  std::size_t above = 0;
  int bin = 0;
  while (bin < kBins - 1 && (above += count[static_cast<std::size_t>(bin)]) < k) ++bin;
  const float top = highest - bin * kBin;
  std::size_t at_top = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const Object::Cell& cell : o.cells)
    if (cell.h >= top - tolerance) {
      ++at_top;
      sum += grid.cellCentre(Index(o.cell.row + cell.dr, o.cell.col + cell.dc)).cast<double>();
    }
  o.top_share = static_cast<float>(at_top) / static_cast<float>(o.cells.size());
  o.top_centre = (sum / static_cast<double>(at_top)).cast<float>();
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
  for (const Segment& s : seg.segments) {
    if (!isCandidate(s.id)) continue;
    for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
      const std::uint32_t i = *it, c = i % cols, r = i / cols;
      for (const std::uint32_t b : {c + 1 < cols ? l[i + 1] : 0u, r + 1 < rows ? l[i + cols] : 0u})
        if (b != s.id && isCandidate(b))
          seg_parent_[findRoot(seg_parent_, s.id)] = findRoot(seg_parent_, b);
    }
  }
  for (const Segment& s : seg.segments)
    if (isCandidate(s.id))
      group_cells_[findRoot(seg_parent_, s.id)] += static_cast<std::uint32_t>(s.cell_count);
}

void ObjectDetection::markCandidates(const HeightGrid& grid, const SegmentationResult& seg,
                                     const Eigen::Vector3f& base) {
  const GridGeometry& g = grid.geometry();
  if (slot_.size() != g.size()) slot_.assign(g.size(), kNone);
  const float connect = 0.5f * params_.min_rise;
  const float cell_area = g.resolution() * g.resolution();
  const float res = g.resolution(), x0 = g.origin().x() + 0.5f * res,
              y0 = g.origin().y() + 0.5f * res;
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols());
  const float* h = grid.data().data();
  // Touching candidate segments larger together than max_area are floor or wall (a
  // striped far floor, a wall's fringe), not objects: none of their cells is a candidate.
  auto kept = [&](const Segment& s) {
    return seg_parent_[s.id] != kNone &&
           group_cells_[findRoot(seg_parent_, s.id)] * cell_area <= params_.max_area;
  };
  std::size_t count = 0;
  for (const Segment& s : seg.segments) count += kept(s) ? s.cell_count : 0;
  // Sized first and written field by field: push_back of a braced Candidate built it on
  // the stack in pieces and read it back whole, a store-forwarding stall per cell.
  for (auto* v :
       {&parent_, &queue_, &part_cells_, &group_of_, &cand_group_, &order_, &group_begin_, &fill_})
    reserveFor(*v, count + 1);
  reserveFor(cand_, count);
  reserveFor(part_top_, count);
  reserveFor(stepped_, count);
  reserveFor(steps_, 2 * count);  // each raised cell looks at two neighbours
  reserveFor(by_height_, count);
  reserveFor(bin_start_, 512);  // 1 cm bins: up to 5 m above the support
  cand_.resize(count);
  parent_.resize(count);
  std::uint32_t k = 0;
  for (const Segment& s : seg.segments) {
    if (!kept(s)) continue;
    for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it, ++k) {
      const std::uint32_t i = *it, r = i / cols, c = i - r * cols;
      const float above = h[i] - (base.x() * (x0 + c * res) + base.y() * (y0 + r * res) + base.z());
      slot_[i] = k;
      Candidate& cand = cand_[k];
      cand.cell = i;
      cand.r = r;
      cand.c = c;
      cand.segment = s.id;
      cand.above = above;
      cand.raised = above >= connect;
      cand.planar = s.cls == CellClass::Planar;
      parent_[k] = cand.raised ? k : kNone;  // low cells are placed later
    }
  }
}

void ObjectDetection::addSupportRing(const HeightGrid& grid, const SegmentationResult& seg,
                                     std::uint32_t support, const Eigen::Vector3f& base) {
  const GridGeometry& g = grid.geometry();
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols()),
                      rows = static_cast<std::uint32_t>(g.rows());
  const std::uint32_t* l = seg.labels.data().data();
  const auto count = static_cast<std::uint32_t>(cand_.size());
  ring_.clear();
  reserveFor(ring_, 4 * static_cast<std::size_t>(count));  // each cell has 4 neighbours
  for (std::uint32_t k = 0; k < count; ++k) {
    const Candidate& ck = cand_[k];
    if (!ck.raised) continue;
    for (const std::uint32_t i :
         {ck.c + 1 < cols ? ck.cell + 1 : kNone, ck.c > 0 ? ck.cell - 1 : kNone,
          ck.r + 1 < rows ? ck.cell + cols : kNone, ck.r > 0 ? ck.cell - cols : kNone})
      if (i != kNone && l[i] == support && slot_[i] == kNone) {
        slot_[i] = count + static_cast<std::uint32_t>(ring_.size());
        ring_.push_back({i, ck.segment});
      }
  }
  if (ring_.empty()) return;
  const std::size_t total = count + ring_.size();
  for (auto* v :
       {&parent_, &queue_, &part_cells_, &group_of_, &cand_group_, &order_, &group_begin_, &fill_})
    reserveFor(*v, total + 1);
  reserveFor(cand_, total);
  reserveFor(part_top_, total);
  reserveFor(stepped_, total);
  reserveFor(steps_, 2 * total);
  reserveFor(by_height_, total);
  cand_.resize(total);
  parent_.resize(total, kNone);  // low cells, placed by connectRaisedCells
  const float* h = grid.data().data();
  const float res = g.resolution(), x0 = g.origin().x() + 0.5f * res,
              y0 = g.origin().y() + 0.5f * res;
  for (std::size_t n = 0; n < ring_.size(); ++n) {
    const std::uint32_t i = ring_[n].first, r = i / cols, c = i - r * cols;
    Candidate& cand = cand_[count + n];
    cand.cell = i;
    cand.r = r;
    cand.c = c;
    cand.segment = ring_[n].second;  // the raised neighbour's: the support is no candidate
    cand.above = h[i] - (base.x() * (x0 + c * res) + base.y() * (y0 + r * res) + base.z());
    cand.raised = false;
    cand.planar = true;
  }
}

void ObjectDetection::mergeFringeParts() {
  const std::uint32_t n = static_cast<std::uint32_t>(cand_.size());
  // The largest part of each group of touching segments.
  principal_.assign(seg_parent_.size(), kNone);
  for (std::uint32_t k = 0; k < n; ++k) {
    if (parent_[k] != k) continue;  // roots only
    std::uint32_t& best = principal_[findRoot(seg_parent_, cand_[k].segment)];
    if (best == kNone || part_cells_[k] > part_cells_[best]) best = k;
  }
  const float min_cells = params_.min_area / cell_area_;
  for (std::uint32_t k = 0; k < n; ++k) {
    if (parent_[k] != k || part_top_[k] >= params_.split_height) continue;
    if (stepped_[k] && part_cells_[k] >= min_cells) continue;  // an object beside a step
    const std::uint32_t best = principal_[findRoot(seg_parent_, cand_[k].segment)];
    if (best != k) parent_[k] = best;
  }
}

void ObjectDetection::groupCells() {
  // A counting sort by root, groups in the order of their first listed cell (sorting the
  // cells cost more than the rest of the detection). No allocation once warm.
  const std::uint32_t n = static_cast<std::uint32_t>(cand_.size());
  group_of_.assign(n, kNone);
  cand_group_.clear();
  group_begin_.clear();  // first the counts, then the starts
  for (std::uint32_t k = 0; k < n; ++k) {
    if (parent_[k] == kNone) {
      cand_group_.push_back(kNone);
      continue;
    }
    const std::uint32_t root = parent_[parent_[k]];  // a fringe part's root points at its principal
    if (group_of_[root] == kNone) {
      group_of_[root] = static_cast<std::uint32_t>(group_begin_.size());
      group_begin_.push_back(0u);
    }
    ++group_begin_[group_of_[root]];
    cand_group_.push_back(group_of_[root]);
  }
  std::uint32_t total = 0;
  for (std::uint32_t& c : group_begin_) total += std::exchange(c, total);
  group_begin_.push_back(total);
  order_.resize(total);
  fill_.assign(group_begin_.begin(), group_begin_.end() - 1);
  for (std::uint32_t k = 0; k < n; ++k)
    if (cand_group_[k] != kNone) order_[fill_[cand_group_[k]]++] = k;
  for (const Candidate& c : cand_) slot_[c.cell] = kNone;  // the grid-sized table is clean again
}

}  // namespace predmap
