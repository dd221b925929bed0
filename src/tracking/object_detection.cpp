#include <predmap/common/error.h>
#include <predmap/tracking/object_detection.h>

#include <cmath>
#include <map>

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
  objects.clear();
  const GridGeometry& g = grid.geometry();
  if (seg.labels.geometry() != g || seg.labels.size() != g.size())
    throw Error("ObjectDetection::detect: the segmentation's grid is not the height grid's");
  // The support: the largest planar segment.
  const Segment* support = nullptr;
  for (const Segment& s : seg.segments)
    if (s.cls == CellClass::Planar && (!support || s.cell_count > support->cell_count)) support = &s;
  auto candidate = [&](std::uint32_t id) {
    return id != 0 && (!support || id != support->id) && seg.segments[id - 1].area < params_.max_area;
  };
  // Merge touching candidates.
  const std::size_t n = seg.segments.size() + 1;
  parent_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) parent_[i] = i;
  const std::uint32_t* l = seg.labels.data().data();
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const std::uint32_t a = l[r * g.cols() + c];
      if (!candidate(a)) continue;
      for (const std::uint32_t b : {c + 1 < g.cols() ? l[r * g.cols() + c + 1] : 0u,
                                    r + 1 < g.rows() ? l[(r + 1) * g.cols() + c] : 0u})
        if (b != a && candidate(b)) parent_[findRoot(parent_, a)] = findRoot(parent_, b);
    }
  // Gather each merged candidate's cells.
  std::map<std::uint32_t, std::vector<std::uint32_t>> groups;
  for (std::uint32_t id = 1; id < n; ++id)
    if (candidate(id)) groups[findRoot(parent_, id)].push_back(id);
  const float cell_area = g.resolution() * g.resolution();
  for (const auto& [root, ids] : groups) {
    Object o;
    o.stamp = stamp;
    o.segments = ids;
    std::size_t count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    float top_above = -INFINITY;
    Index lo(g.rows(), g.cols()), hi(-1, -1);
    for (const std::uint32_t id : ids) {
      const Segment& s = seg.segments[id - 1];
      for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
        const Index i(static_cast<int>(*it / g.cols()), static_cast<int>(*it % g.cols()));
        const Position p = g.cellCentre(i);
        const float h = grid(i);
        sum += Eigen::Vector3d(p.x(), p.y(), h);
        ++count;
        lo = lo.min(i), hi = hi.max(i);
        // Height above the support's plane n.p + d = 0 (vertical distance).
        const float base = support ? -(support->plane[0] * p.x() + support->plane[1] * p.y() + support->plane[3]) /
                                         support->plane[2]
                                   : 0.f;
        top_above = std::max(top_above, h - base);
      }
    }
    o.area = count * cell_area;
    if (count == 0 || o.area < params_.min_area || o.area > params_.max_area || top_above < params_.min_height)
      continue;
    o.centroid = (sum / static_cast<double>(count)).cast<float>();
    o.height = top_above;
    o.min = g.cellCentre(lo);
    o.max = g.cellCentre(hi);
    Index ci;
    if (!g.index(o.centroid.head<2>(), ci)) ci = (lo + hi) / 2;
    o.cells.reserve(count);
    for (const std::uint32_t id : ids) {
      const Segment& s = seg.segments[id - 1];
      for (auto it = seg.cellsBegin(s); it != seg.cellsEnd(s); ++it) {
        const int r = static_cast<int>(*it / g.cols()), c = static_cast<int>(*it % g.cols());
        o.cells.push_back({r - ci.x(), c - ci.y(), grid(r, c)});
      }
    }
    objects.push_back(std::move(o));
  }
}

}  // namespace predmap
