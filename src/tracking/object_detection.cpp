#include <predmap/common/error.h>
#include <predmap/tracking/object_detection.h>

#include <cmath>
#include <algorithm>

namespace predmap {

void ObjectDetection::setParameters(const Parameters& p) {
  if (!(p.min_area >= 0.f) || !std::isfinite(p.min_area))
    detail::throwInvalid("ObjectDetection", "min_area", p.min_area, "must be >= 0");
  if (!(p.max_area >= p.min_area) || !std::isfinite(p.max_area))
    detail::throwInvalid("ObjectDetection", "max_area", p.max_area, "must be finite and >= min_area");
  if (!std::isfinite(p.min_height)) detail::throwInvalid("ObjectDetection", "min_height", p.min_height, "must be finite");
  if (!(p.split_height >= 0.f) || !std::isfinite(p.split_height))
    detail::throwInvalid("ObjectDetection", "split_height", p.split_height, "must be finite and >= 0");
  params_ = p;
}

namespace {
std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}
}  // namespace

void ObjectDetection::detect(const HeightGrid& grid, const SegmentationResult& seg, double stamp,
                             std::vector<Object>& objects) {
  // objects keeps its elements' storage from call to call (no allocation per cycle).
  const GridGeometry& g = grid.geometry();
  if (seg.labels.geometry() != g || seg.labels.size() != g.size()) {
    objects.clear();
    throw Error("ObjectDetection::detect: the segmentation's grid is not the height grid's");
  }
  const Segment* support = seg.largestPlanar();
  // The support's height under a point: n.p + d = 0 solved for z.
  Eigen::Vector3f base(0.f, 0.f, 0.f);  // z = base.x x + base.y y + base.z
  if (support) base = Eigen::Vector3f(-support->plane[0], -support->plane[1], -support->plane[3]) / support->plane[2];
  mergeTouchingSegments(seg, support);
  markCandidates(grid, seg, base);
  connectRaisedCells(g);
  mergeFringeParts(seg);
  groupCells();

  const float cell_area = g.resolution() * g.resolution();
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols());
  const std::uint32_t* labels = seg.labels.data().data();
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
      const int r = static_cast<int>(*it / cols), c = static_cast<int>(*it - r * cols);
      const Position p = g.cellCentre(Index(r, c));
      const float h = grid.data().data()[*it];
      sum += Eigen::Vector3d(p.x(), p.y(), h);
      lo = lo.min(Index(r, c)), hi = hi.max(Index(r, c));
      top_above = std::max(top_above, h - (base.x() * p.x() + base.y() * p.y() + base.z()));
      scratch_.push_back({r, c, h});
    }
    if (top_above < params_.min_height) continue;
    if (found == objects.size()) objects.emplace_back();
    Object& o = objects[found++];
    o.stamp = stamp;
    o.segments.clear();
    for (const std::uint32_t* it = first; it != last; ++it)
      if (std::find(o.segments.begin(), o.segments.end(), labels[*it]) == o.segments.end())
        o.segments.push_back(labels[*it]);
    std::sort(o.segments.begin(), o.segments.end());
    o.area = area;
    o.centroid = (sum / static_cast<double>(count)).cast<float>();
    o.height = top_above;
    o.min = g.cellCentre(lo);
    o.max = g.cellCentre(hi);
    Index ci;
    if (!g.index(o.centroid.head<2>(), ci)) ci = (lo + hi) / 2;
    o.cell = ci;
    if (o.cells.capacity() < scratch_.size()) o.cells.reserve(scratch_.size() * 3 / 2);  // headroom
    o.cells.assign(scratch_.begin(), scratch_.end());
    for (Object::Cell& cell : o.cells) cell.dr -= ci.x(), cell.dc -= ci.y();
  }
  objects.resize(found);
}

void ObjectDetection::mergeTouchingSegments(const SegmentationResult& seg, const Segment* support) {
  const GridGeometry& g = seg.labels.geometry();
  auto candidate = [&](std::uint32_t id) {
    return id != 0 && (!support || id != support->id) && seg.segments[id - 1].area < params_.max_area;
  };
  const std::size_t n = seg.segments.size() + 1;
  seg_parent_.resize(n);
  group_cells_.assign(n, 0u);
  for (std::uint32_t i = 0; i < n; ++i) seg_parent_[i] = candidate(i) ? i : kNone;
  // Only the candidates' own cells are visited (not the whole grid): looking right and
  // down from every candidate cell finds every pair of touching candidates.
  const std::uint32_t* l = seg.labels.data().data();
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols()), rows = static_cast<std::uint32_t>(g.rows());
  for (const Segment& s : seg.segments) {
    if (!candidate(s.id)) continue;
    for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
      const std::uint32_t i = *it, c = i % cols, r = i / cols;
      for (const std::uint32_t b : {c + 1 < cols ? l[i + 1] : 0u, r + 1 < rows ? l[i + cols] : 0u})
        if (b != s.id && candidate(b)) seg_parent_[findRoot(seg_parent_, s.id)] = findRoot(seg_parent_, b);
    }
  }
  for (const Segment& s : seg.segments)
    if (candidate(s.id)) group_cells_[findRoot(seg_parent_, s.id)] += static_cast<std::uint32_t>(s.cell_count);
}

void ObjectDetection::markCandidates(const HeightGrid& grid, const SegmentationResult& seg,
                                     const Eigen::Vector3f& base) {
  const GridGeometry& g = grid.geometry();
  epoch_ += 2;
  if (epoch_ < 2) {  // wrapped: forget every mark
    std::fill(mark_.begin(), mark_.end(), 0u);
    epoch_ = 2;
  }
  mark_.resize(g.size(), 0u);
  parent_.resize(g.size());
  candidates_.clear();
  above_.clear();
  const float connect = 0.5f * params_.min_height;
  const float cell_area = g.resolution() * g.resolution();
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols());
  for (const Segment& s : seg.segments) {
    // Touching candidate segments larger together than max_area are floor or wall (a
    // striped far floor, a wall's fringe), not objects: none of their cells is a candidate.
    if (seg_parent_[s.id] == kNone || group_cells_[findRoot(seg_parent_, s.id)] * cell_area > params_.max_area)
      continue;
    for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
      const std::uint32_t i = *it, r = i / cols, c = i - r * cols;
      const Position p = g.cellCentre(Index(static_cast<int>(r), static_cast<int>(c)));
      const bool raised = grid.data().data()[i] - (base.x() * p.x() + base.y() * p.y() + base.z()) >= connect;
      // (the height above the support is kept per candidate for mergeFringeParts)
      mark_[i] = raised ? epoch_ + 1 : epoch_;
      parent_[i] = raised ? i : kNone;
      candidates_.push_back(i);
      above_.push_back(grid.data().data()[i] - (base.x() * p.x() + base.y() * p.y() + base.z()));
    }
  }
}

void ObjectDetection::connectRaisedCells(const GridGeometry& g) {
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols()), rows = static_cast<std::uint32_t>(g.rows());
  const std::uint32_t raised = epoch_ + 1, low = epoch_;
  // Raised cells connect to raised 4-neighbours (looking right and down from each finds
  // every pair).
  for (const std::uint32_t i : candidates_) {
    if (mark_[i] != raised) continue;
    const std::uint32_t c = i % cols, r = i / cols;
    if (c + 1 < cols && mark_[i + 1] == raised) parent_[findRoot(parent_, i)] = findRoot(parent_, i + 1);
    if (r + 1 < rows && mark_[i + cols] == raised) parent_[findRoot(parent_, i)] = findRoot(parent_, i + cols);
  }
  // Low cells (a rim on the floor, the floor between two close objects) go to the object
  // nearest through low cells: a breadth-first search from every raised cell at once, so a
  // band of low cells between two objects is cut down its middle and never joins them.
  queue_.clear();
  for (const std::uint32_t i : candidates_)
    if (mark_[i] == raised) queue_.push_back(i);
  for (std::size_t head = 0; head < queue_.size(); ++head) {
    const std::uint32_t i = queue_[head], c = i % cols, r = i / cols;
    const std::uint32_t root = findRoot(parent_, i);
    for (const std::uint32_t b : {c + 1 < cols ? i + 1 : i, c > 0 ? i - 1 : i, r + 1 < rows ? i + cols : i,
                                  r > 0 ? i - cols : i})
      if (b != i && mark_[b] == low && parent_[b] == kNone) {
        parent_[b] = root;
        queue_.push_back(b);
      }
  }
}

void ObjectDetection::mergeFringeParts(const SegmentationResult& seg) {
  part_cells_.resize(parent_.size());
  part_top_.resize(parent_.size());
  for (const std::uint32_t i : candidates_)
    if (parent_[i] != kNone) {
      const std::uint32_t root = findRoot(parent_, i);
      part_cells_[root] = 0;
      part_top_[root] = -INFINITY;
    }
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    const std::uint32_t i = candidates_[k];
    if (parent_[i] == kNone) continue;
    const std::uint32_t root = findRoot(parent_, i);
    ++part_cells_[root];
    part_top_[root] = std::max(part_top_[root], above_[k]);
  }
  // The largest part of each group of touching segments.
  const std::uint32_t* labels = seg.labels.data().data();
  principal_.assign(seg_parent_.size(), kNone);
  for (const std::uint32_t i : candidates_) {
    if (parent_[i] != i) continue;  // roots only
    std::uint32_t& best = principal_[findRoot(seg_parent_, labels[i])];
    if (best == kNone || part_cells_[i] > part_cells_[best]) best = i;
  }
  for (const std::uint32_t i : candidates_) {
    if (parent_[i] != i || part_top_[i] >= params_.split_height) continue;
    const std::uint32_t best = principal_[findRoot(seg_parent_, labels[i])];
    if (best != i) parent_[i] = best;
  }
}

void ObjectDetection::groupCells() {
  // Cells grouped by root in ascending order of the cell offsets (a sorted vector, not a
  // map, so that a cycle does not allocate once warm).
  pairs_.clear();
  for (const std::uint32_t i : candidates_) {
    if (parent_[i] == kNone) continue;
    pairs_.push_back({findRoot(parent_, i), i});  // a low cell's chain goes through its raised neighbour
  }
  std::sort(pairs_.begin(), pairs_.end());
  order_.clear();
  group_begin_.clear();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (k == 0 || pairs_[k].first != pairs_[k - 1].first) group_begin_.push_back(static_cast<std::uint32_t>(k));
    order_.push_back(pairs_[k].second);
  }
  group_begin_.push_back(static_cast<std::uint32_t>(pairs_.size()));
}

}  // namespace predmap
