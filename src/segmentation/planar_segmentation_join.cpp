// PlanarSegmentation's steps 4 and 6 (planar_segmentation.h): touching regions that lie on
// one plane are joined, and unlabelled cells on a planar segment's plane join it.
#include <predmap/common/simd.h>
#include <predmap/segmentation/planar_segmentation.h>

#include "planar_segmentation_detail.h"

#include <algorithm>
#include <cmath>

namespace predmap {

using detail::fitPlane;
using detail::kEligible;
using detail::kHasNormal;
using detail::rmsDistance;

namespace {
// How many cells of a row start a touching pair of two labelled regions with the cell in
// next (the next column's or the next row's): an integer count, so that it vectorizes.
PREDMAP_SIMD_CLONES
int touchingInRow(const std::uint32_t* __restrict label, const std::uint32_t* __restrict next,
                  int n) {
  int count = 0;
  for (int c = 0; c < n; ++c) count += (label[c] != 0) & (next[c] != 0) & (label[c] != next[c]);
  return count;
}

// Calls pair(i, j) for every two 4-neighbouring cells of two different labelled regions
// (a vectorized count per row first: most rows hold no such pair).
template <typename Pair>
void forEachTouchingPair(const std::uint32_t* label, int rows, int cols, Pair&& pair) {
  const auto both = [&](std::size_t i, std::size_t j) {
    if (label[i] != 0 && label[j] != 0 && label[i] != label[j]) pair(i, j);
  };
  for (int r = 0; r < rows; ++r) {
    const std::size_t row = static_cast<std::size_t>(r) * cols;
    const std::uint32_t* l = label + row;
    if (touchingInRow(l, l + 1, cols - 1) > 0)
      for (int c = 0; c + 1 < cols; ++c) both(row + c, row + c + 1);
    if (r + 1 < rows && touchingInRow(l, l + cols, cols) > 0)
      for (int c = 0; c < cols; ++c) both(row + c, row + c + cols);
  }
}
}  // namespace

void PlanarSegmentation::collectTouching(const HeightGrid& grid, const SegmentationResult& out) {
  // Every labelled cell here was grown by growPlanar: the touching pairs of regions, from
  // a vectorized count per row first (most rows hold none).
  const int rows = grid.rows(), cols = grid.cols();
  const std::uint32_t* label = out.labels.data().data();
  const float* h = grid.data().data();
  touching_.clear();
  // Each touching pair of cells: its regions (smaller id first) and the height step from
  // the smaller id's cell to the other's.
  forEachTouchingPair(label, rows, cols, [&](std::size_t i, std::size_t j) {
    const std::uint32_t a = label[i], b = label[j];
    touching_.push_back({std::min(a, b), std::max(a, b), a < b ? h[j] - h[i] : h[i] - h[j], 1});
  });
  // One entry per pair of regions, with the summed steps of its touching cells.
  std::sort(touching_.begin(), touching_.end(),
            [](const Touch& x, const Touch& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  std::size_t pairs = 0;
  for (const Touch& t : touching_) {
    if (pairs > 0 && touching_[pairs - 1].a == t.a && touching_[pairs - 1].b == t.b) {
      touching_[pairs - 1].step += t.step;
      ++touching_[pairs - 1].count;
    } else {
      touching_[pairs++] = t;
    }
  }
  touching_.resize(pairs);
}

void PlanarSegmentation::mergeCoplanarRegions(const HeightGrid& grid, SegmentationResult& out) {
  const std::size_t n = out.segments.size();
  if (params_.coplanar_ratio <= 0.f || n < 2) return;
  collectTouching(grid, out);
  if (touching_.empty()) return;
  root_.resize(n + 1);
  for (std::uint32_t i = 0; i <= n; ++i) root_[i] = i;
  const auto find = [&](std::uint32_t x) {
    while (root_[x] != x) x = root_[x] = root_[root_[x]];
    return x;
  };
  bool joined = false;
  for (const Touch& t : touching_) {
    const std::uint32_t ra = find(t.a), rb = find(t.b);
    if (ra == rb) continue;
    const Moments& ma = moments_[ra - 1];
    const Moments& mb = moments_[rb - 1];
    // One plane for both: each part's cells lie as close to the union's plane as the
    // noisier part's lie to its own (a step between them lifts one part off it).
    // (A part of fewer than 3 cells has no plane of its own: deviation 0.)
    Eigen::Vector3d abc;
    double dev_a = 0.0, dev_b = 0.0, union_dev = 0.0;
    if (!fitPlane(ma, abc, dev_a)) dev_a = 0.0;
    if (!fitPlane(mb, abc, dev_b)) dev_b = 0.0;
    Moments both = ma;
    both += mb;
    if (!fitPlane(both, abc, union_dev) || !(union_dev <= params_.max_deviation)) continue;
    // A step where they touch: a plane tilted between two flat regions a step apart lies
    // within a quarter of the step of both, so the union's fit alone cannot tell.
    // Two regions each too small to be planar (a small top that noise split in two) have
    // no other way to become planar, and a small region's deviation is itself uncertain:
    // they join within step 6's tolerance for cells on a plane when that is the wider.
    const bool both_small = ma.n < params_.min_planar_cells && mb.n < params_.min_planar_cells;
    const double ratio = both_small ? std::max(params_.coplanar_ratio, params_.on_plane_ratio)
                                    : params_.coplanar_ratio;
    const double tolerance =
        std::max<double>(params_.coplanar_floor, ratio * std::max(dev_a, dev_b));
    if (!(std::abs(t.step / t.count) <= tolerance)) continue;
    if (!(rmsDistance(ma, abc) <= tolerance && rmsDistance(mb, abc) <= tolerance)) continue;
    const bool a_larger = ma.n >= mb.n;
    const std::uint32_t keep = a_larger ? ra : rb, gone = a_larger ? rb : ra;
    root_[gone] = keep;
    moments_[keep - 1] = both;
    joined = true;
  }
  if (joined) joinRegions(grid, out);
}

void PlanarSegmentation::joinRegions(const HeightGrid& grid, SegmentationResult& out) {
  // Each root keeps its place in the order of segments (ids stay 1..m), its cells followed
  // by those of the regions that joined it, in the order of their ids.
  const std::uint32_t n = static_cast<std::uint32_t>(out.segments.size());
  for (std::uint32_t id = 1; id <= n; ++id) {
    std::uint32_t r = id;
    while (root_[r] != r) r = root_[r];
    root_[id] = r;
  }
  segments_copy_.assign(out.segments.begin(), out.segments.end());
  new_id_.assign(n + 1, 0u);
  fill_.assign(n + 1, 0u);
  std::uint32_t next = 0;
  for (std::uint32_t id = 1; id <= n; ++id)
    if (root_[id] == id) new_id_[id] = ++next;
  std::vector<std::uint32_t>& count = fill_;  // cells per root, then each root's next slot
  for (std::uint32_t id = 1; id <= n; ++id) count[root_[id]] += segments_copy_[id - 1].cell_count;
  out.segments.resize(next);
  std::uint32_t start = 0;
  for (std::uint32_t id = 1; id <= n; ++id) {
    if (root_[id] != id) continue;
    Segment& s = out.segments[new_id_[id] - 1];
    s = segments_copy_[id - 1];
    s.id = new_id_[id];
    s.first_cell = start;
    s.cell_count = count[id];
    count[id] = start;
    start += s.cell_count;
  }
  cells_copy_.assign(out.cells.begin(), out.cells.begin() + start);
  std::uint32_t* label = out.labels.data().data();
  for (std::uint32_t id = 1; id <= n; ++id) {
    const Segment& old = segments_copy_[id - 1];
    const std::uint32_t to = new_id_[root_[id]];
    std::uint32_t& slot = count[root_[id]];
    const std::uint32_t* from = cells_copy_.data() + old.first_cell;
    std::copy(from, from + old.cell_count, out.cells.data() + slot);
    slot += old.cell_count;
    if (to != id)  // (most keep their id: the floor, grown first, keeps 1)
      for (std::uint32_t k = 0; k < old.cell_count; ++k) label[from[k]] = to;
  }
  // The sums move to the new ids (each new id <= its old one); the joined regions, whose
  // sums are those of their parts, are fitted and classified again.
  for (std::uint32_t id = 1; id <= n; ++id) {
    if (root_[id] != id) continue;
    Segment& s = out.segments[new_id_[id] - 1];
    moments_[s.id - 1] = moments_[id - 1];
    if (s.cell_count == segments_copy_[id - 1].cell_count) continue;
    applyFit(grid.geometry(), s);
    classify(grid, s, true, out, false);
  }
}

bool PlanarSegmentation::preparePlanes(const GridGeometry& g, const SegmentationResult& out) {
  planes_.resize(out.segments.size() + 1);
  planes_[0].tolerance = -1.f;
  bool any = false;
  for (const Segment& s : out.segments) {
    PlaneRow& p = planes_[s.id];
    p.tolerance = -1.f;
    if (s.cls != CellClass::Planar || !s.plane.allFinite()) continue;
    const Eigen::Vector3f z = detail::planeOverCells(g, s.plane);
    p.z0 = z[0], p.zr = z[1], p.zc = z[2];
    p.tolerance = std::max(params_.coplanar_floor, params_.on_plane_ratio * s.deviation);
    any = true;
  }
  return any;
}

void PlanarSegmentation::moveOffPlaneCells(const HeightGrid& grid, SegmentationResult& out) {
  const int rows = grid.rows(), cols = grid.cols();
  const float* h = grid.data().data();
  std::uint32_t* label = out.labels.data().data();
  // Off its own plane and on the plane of the planar segment it touches: the cell is that
  // segment's (the distances in units of each plane's tolerance).
  const auto offBy = [&](std::uint32_t id, std::uint32_t i) {
    const PlaneRow& p = planes_[id];
    const float r = static_cast<float>(i / cols), c = static_cast<float>(i % cols);
    return std::abs(h[i] - (p.z0 + p.zr * r + p.zc * c)) / p.tolerance;
  };
  // Cells of a planar segment that touch another planar segment; a cell that moves puts
  // its neighbours back.
  queue_.clear();
  forEachTouchingPair(label, rows, cols, [&](std::size_t i, std::size_t j) {
    if (planes_[label[i]].tolerance > 0.f && planes_[label[j]].tolerance > 0.f) {
      queue_.push_back(static_cast<std::uint32_t>(i));
      queue_.push_back(static_cast<std::uint32_t>(j));
    }
  });
  lost_.assign(out.segments.size() + 1, 0u);
  for (std::size_t q = 0; q < queue_.size(); ++q) {
    const std::uint32_t i = queue_[q], from = label[i];
    // Off by a step's height too (plateau_step, as step 5's rim test): a smooth plane's
    // tolerance can be 1-2 cm, and cells that little off it are no step's.
    // (A segment keeps at least 3 cells: its plane stays determined.)
    if (planes_[from].tolerance <= 0.f || out.segments[from - 1].cell_count - lost_[from] <= 3 ||
        offBy(from, i) <= std::max(1.f, params_.plateau_step / planes_[from].tolerance))
      continue;
    const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
    const std::uint32_t around[4] = {c > 0 ? label[i - 1] : 0u, c + 1 < cols ? label[i + 1] : 0u,
                                     r > 0 ? label[i - cols] : 0u,
                                     r + 1 < rows ? label[i + cols] : 0u};
    std::uint32_t best = 0;
    float best_score = 1.f;
    const Eigen::Vector3f own = out.segments[from - 1].plane.head<3>();
    for (const std::uint32_t id : around) {
      if (id == from || planes_[id].tolerance <= 0.f) continue;
      // A step's faces are parallel; two planes at an angle meet in a crease, where a
      // cell near both is no one's rim.
      if (!(std::abs(own.dot(out.segments[id - 1].plane.head<3>())) >= cos_step_parallel_))
        continue;
      const float score = offBy(id, i);
      if (score <= best_score) best = id, best_score = score;
    }
    if (best == 0) continue;
    label[i] = best;
    ++lost_[from];
    moved_.push_back({i, from});
    absorbed_.push_back(i);
    if (c > 0) queue_.push_back(i - 1);
    if (c + 1 < cols) queue_.push_back(i + 1);
    if (r > 0) queue_.push_back(i - cols);
    if (r + 1 < rows) queue_.push_back(i + cols);
  }
}

void PlanarSegmentation::absorbOnPlaneCells(const HeightGrid& grid, SegmentationResult& out) {
  if (params_.on_plane_ratio <= 0.f || !preparePlanes(grid.geometry(), out)) return;
  absorbed_.clear();
  moved_.clear();
  moveOffPlaneCells(grid, out);
  const int rows = grid.rows(), cols = grid.cols();
  const float* h = grid.data().data();
  const std::uint8_t* f = flags_.data();
  std::uint32_t* label = out.labels.data().data();
  const Segment* largest = params_.support_takes_edges ? out.largestPlanar() : nullptr;
  const std::uint32_t support = largest ? largest->id : 0u;  // best is never 0 below
  // The cells to look at: the unlabelled known ones (a vectorized count per row first: a
  // floor's rows hold few); a cell taken puts its unlabelled neighbours back in the queue.
  queue_.clear();
  for (int r = 0; r < rows; ++r) {
    const std::size_t row = static_cast<std::size_t>(r) * cols;
    if (detail::unlabelledInRow(h + row, label + row, cols) == 0) continue;
    for (int c = 0; c < cols; ++c)
      if (label[row + c] == 0 && h[row + c] - h[row + c] == 0.f)
        queue_.push_back(static_cast<std::uint32_t>(row + c));
  }
  for (std::size_t q = 0; q < queue_.size(); ++q) {
    const std::uint32_t i = queue_[q];
    if (label[i] != 0) continue;
    const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
    const std::uint32_t around[4] = {c > 0 ? label[i - 1] : 0u, c + 1 < cols ? label[i + 1] : 0u,
                                     r > 0 ? label[i - cols] : 0u,
                                     r + 1 < rows ? label[i + cols] : 0u};
    std::uint32_t best = 0;
    float best_score = 1.f;  // |distance| / tolerance: the closest plane within tolerance
    for (const std::uint32_t id : around) {
      const PlaneRow& p = planes_[id];
      if (p.tolerance < 0.f) continue;
      const float score = std::abs(h[i] - (p.z0 + p.zr * r + p.zc * c)) / p.tolerance;
      if (score <= best_score) best = id, best_score = score;
    }
    if (best == 0) continue;
    // A cell without a normal within max_slope joins only where the segment surrounds it
    // on 3 sides (a noise pit inside a top); on the segment's rim it may be an edge. But a
    // cell on the support's plane whose normal is steep is floor beside an object (its 3x3
    // window holds the object's side): it joins the support.
    const bool floor_edge = (f[i] & kHasNormal) && best == support;
    if (!(f[i] & kEligible) && !floor_edge &&
        (around[0] == best) + (around[1] == best) + (around[2] == best) + (around[3] == best) < 3)
      continue;
    label[i] = best;
    absorbed_.push_back(i);
    const auto requeue = [&](std::uint32_t j) {
      if (label[j] == 0 && h[j] - h[j] == 0.f) queue_.push_back(j);
    };
    if (c > 0) requeue(i - 1);
    if (c + 1 < cols) requeue(i + 1);
    if (r > 0) requeue(i - cols);
    if (r + 1 < rows) requeue(i + cols);
  }
  if (!absorbed_.empty()) appendAbsorbed(grid, out);
}

void PlanarSegmentation::appendAbsorbed(const HeightGrid& grid, SegmentationResult& out) {
  const std::uint32_t n = static_cast<std::uint32_t>(out.segments.size());
  const std::uint32_t* label = out.labels.data().data();
  std::vector<std::uint32_t>& extra = new_id_;  // cells absorbed per segment id
  extra.assign(n + 1, 0u);
  for (const std::uint32_t i : absorbed_) ++extra[label[i]];
  cells_copy_.assign(out.cells.begin(), out.cells.begin() + cursor_);
  fill_.assign(n + 1, 0u);
  std::uint32_t start = 0;
  for (Segment& s : out.segments) {
    const auto from = cells_copy_.begin() + s.first_cell;
    s.first_cell = start;
    if (moved_.empty()) {
      std::copy(from, from + s.cell_count, out.cells.begin() + start);
    } else {  // without the cells that moved to another segment (moveOffPlaneCells)
      const std::uint32_t id = s.id;
      s.cell_count = static_cast<std::uint32_t>(
          std::copy_if(from, from + s.cell_count, out.cells.begin() + start,
                       [&](std::uint32_t i) { return label[i] == id; }) -
          (out.cells.begin() + start));
    }
    fill_[s.id] = start + s.cell_count;  // where its absorbed cells go
    start += s.cell_count + extra[s.id];
  }
  for (const std::uint32_t i : absorbed_) out.cells[fill_[label[i]]++] = i;
  cursor_ = start;
  removeMovedSums(grid, out);
  // The planes are fitted again with the new cells' sums added (their class stays: every
  // new cell lies on the plane, and a segment that lost cells lost cells off its plane).
  for (Segment& s : out.segments) {
    if (extra[s.id] == 0) {
      if (lost_[s.id] != 0) applyFit(grid.geometry(), s);  // (lost_: moveOffPlaneCells)
      continue;
    }
    const std::uint32_t* added = out.cells.data() + s.first_cell + s.cell_count;
    packCells(added, extra[s.id], grid.cols());
    PlaneSums sums;
    sums.accumulate(rc_.data(), added, grid.data().data(), extra[s.id],
                    grid.geometry().resolution());
    moments_[s.id - 1] += sums;
    s.cell_count += extra[s.id];
    applyFit(grid.geometry(), s);
  }
}

void PlanarSegmentation::removeMovedSums(const HeightGrid& grid, SegmentationResult& out) {
  // The sums of the cells that moved away leave their old segments' (a few cells, one by
  // one); a segment that lost a cell on its bounds finds its bounds again from its cells.
  const int cols = grid.cols();
  constexpr std::uint32_t kOnBounds = 0x80000000u;  // a flag in lost_
  for (const Moved& m : moved_) {
    packCells(&m.cell, 1, cols);
    PlaneSums one;
    one.accumulate(rc_.data(), &m.cell, grid.data().data(), 1, grid.geometry().resolution());
    Moments& s = moments_[m.from - 1];
    s -= one;
    if (one.min_r == s.min_r || one.min_r == s.max_r || one.min_c == s.min_c ||
        one.min_c == s.max_c)
      lost_[m.from] |= kOnBounds;
  }
  for (Segment& seg : out.segments) {
    if (!(lost_[seg.id] & kOnBounds)) continue;
    Moments& s = moments_[seg.id - 1];
    s.min_r = s.min_c = 0xffffu, s.max_r = s.max_c = 0;
    for (std::uint32_t k = 0; k < seg.cell_count; ++k) {
      const std::uint32_t i = out.cells[seg.first_cell + k];
      const std::uint32_t r = i / cols, c = i % cols;
      s.min_r = std::min(s.min_r, r), s.max_r = std::max(s.max_r, r);
      s.min_c = std::min(s.min_c, c), s.max_c = std::max(s.max_c, c);
    }
  }
}

}  // namespace predmap
