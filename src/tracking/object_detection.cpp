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
  auto candidate = [&](std::uint32_t id) {
    return id != 0 && (!support || id != support->id) && seg.segments[id - 1].area < params_.max_area;
  };
  // Merge touching candidates.
  const std::size_t n = seg.segments.size() + 1;
  parent_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) parent_[i] = i;
  // Only the candidates' own cells are visited (not the whole grid): looking right and
  // down from every candidate cell finds every pair of touching candidates.
  const std::uint32_t* l = seg.labels.data().data();
  const std::uint32_t cols = static_cast<std::uint32_t>(g.cols()), rows = static_cast<std::uint32_t>(g.rows());
  for (const Segment& s : seg.segments) {
    if (!candidate(s.id)) continue;
    for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
      const std::uint32_t i = *it, c = i % cols, r = i / cols;
      for (const std::uint32_t b : {c + 1 < cols ? l[i + 1] : 0u, r + 1 < rows ? l[i + cols] : 0u})
        if (b != s.id && candidate(b)) parent_[findRoot(parent_, s.id)] = findRoot(parent_, b);
    }
  }
  // Gather each merged candidate's segment ids, grouped by root in ascending order (a
  // sorted vector rather than a map, so that a cycle does not allocate).
  groups_.clear();
  for (std::uint32_t id = 1; id < n; ++id)
    if (candidate(id)) groups_.push_back({findRoot(parent_, id), id});
  std::sort(groups_.begin(), groups_.end());
  const float cell_area = g.resolution() * g.resolution();
  // The support's height under a point: n.p + d = 0 solved for z.
  Eigen::Vector3f base(0.f, 0.f, 0.f);  // z = base.x x + base.y y + base.z
  if (support) base = Eigen::Vector3f(-support->plane[0], -support->plane[1], -support->plane[3]) / support->plane[2];
  std::size_t found = 0;  // objects[0, found) hold this frame's objects; the rest is reused storage
  for (std::size_t first = 0; first < groups_.size();) {
    std::size_t last = first;
    while (last < groups_.size() && groups_[last].first == groups_[first].first) ++last;
    const std::size_t group_begin = first;
    first = last;
    // One pass over the group's cells: sums, bounds, height above the support, and the
    // cells themselves (made relative to the centroid's cell afterwards).
    scratch_.clear();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    float top_above = -INFINITY;
    Index lo(g.rows(), g.cols()), hi(-1, -1);
    for (std::size_t k = group_begin; k < last; ++k) {
      const Segment& s = seg.segments[groups_[k].second - 1];
      for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
        const int r = static_cast<int>(*it / cols), c = static_cast<int>(*it - r * cols);
        const Position p = g.cellCentre(Index(r, c));
        const float h = grid.data().data()[*it];
        sum += Eigen::Vector3d(p.x(), p.y(), h);
        lo = lo.min(Index(r, c)), hi = hi.max(Index(r, c));
        top_above = std::max(top_above, h - (base.x() * p.x() + base.y() * p.y() + base.z()));
        scratch_.push_back({r, c, h});
      }
    }
    const std::size_t count = scratch_.size();
    const float area = count * cell_area;
    if (count == 0 || area < params_.min_area || area > params_.max_area || top_above < params_.min_height)
      continue;
    if (found == objects.size()) objects.emplace_back();
    Object& o = objects[found++];
    o.stamp = stamp;
    o.segments.clear();
    for (std::size_t k = group_begin; k < last; ++k) o.segments.push_back(groups_[k].second);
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

}  // namespace predmap
