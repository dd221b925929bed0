#include <predmap/common/error.h>
#include <predmap/prediction/prediction_map_set.h>

#include <algorithm>
#include <cmath>

namespace predmap {

PredictionMapSet::MapIndex PredictionMapSet::mapIndex(double t) const {
  MapIndex m;
  const double x = (t - t0_) / dt_;
  if (!(x >= 0.0)) {  // before t0, or NaN
    m.before_start = true;
    return m;
  }
  const int last = maps_ - 1;
  if (t > horizon() + 1e-9) {
    m.index = last;
    m.beyond_horizon = true;
    return m;
  }
  // Compared as a double before the cast: with a tiny time step x can exceed any int.
  const double nearest = std::floor(x + 0.5);
  m.index = nearest >= last ? last : static_cast<int>(nearest);
  return m;
}

void PredictionMapSet::applyPlacements(const Index& i, int k, CellState& s) const {
  bool dynamic = false;
  float top = -INFINITY;
  float edge = s.edge_distance;
  const float res = geometry().resolution();
  for (const PredictedObject& o : objects_) {
    const Placement& pl = placements_[o.first_placement + k];
    const int lr = i.row - (o.window_origin.row + pl.shift.row);
    const int lc = i.col - (o.window_origin.col + pl.shift.col);
    if (lr < 0 || lc < 0 || lr >= o.window_rows || lc >= o.window_cols) continue;
    const std::size_t off = o.window_offset + static_cast<std::size_t>(lr) * o.window_cols + lc;
    const float d = window_distance_[off];
    if (d <= pl.growth_cells) {
      dynamic = true;
      const float h = window_height_[off];
      top = std::max(top, std::isnan(h) ? o.top : h);
    } else {
      // Both sides of an edge count as edge cells (as in the base map): the first cell
      // outside the grown footprint is at distance 0.
      edge = std::min(edge, std::max(0.f, d - pl.growth_cells - 1.f) * res);
    }
  }
  if (dynamic) {
    s.height = top;
    s.label = kDynamicLabel;
    s.cls = CellClass::NonPlanar;
    s.edge_distance = 0.f;
    s.dynamic = true;
  } else {
    s.edge_distance = edge;
  }
}

PredictionMapSet::CellState PredictionMapSet::cell(const Index& i, int k) const {
  CellState s;
  if (!geometry().contains(i) || k < 0 || k >= maps_) return s;
  s.height = base_height_(i);
  s.label = base_label_(i);
  s.cls = base_class_(i);
  s.edge_distance = base_edge_(i);
  if (!objects_.empty()) applyPlacements(i, k, s);
  return s;
}

PredictionMapSet::CellState PredictionMapSet::at(const Position& p, double t) const {
  Index i;
  if (!geometry().index(p, i)) return CellState();
  return cell(i, mapIndex(t).index);
}

PredictionMapSet::FootholdResult PredictionMapSet::checkFoothold(const Foot& foot, double t,
                                                                 float edge_margin) const {
  using Reason = FootholdResult::Reason;
  if (!(edge_margin >= 0.f) || edge_margin > inflation_radius_ + 1e-6f)
    detail::throwInvalid("PredictionMapSet::checkFoothold", "edge_margin", edge_margin,
                         "must be in [0, the inflation radius] (edge distances are capped there)");
  FootholdResult result;
  result.map = mapIndex(t).index;
  const GridGeometry& g = geometry();
  // The corners: all in the map, and their bounding box for the fast path's overlap test.
  Position lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const Position& corner : foot.corners()) {
    Index unused;
    if (!g.index(corner, unused)) {
      result.reason = Reason::OutsideMap;
      return result;
    }
    lo = lo.cwiseMin(corner), hi = hi.cwiseMax(corner);
  }
  Index ilo = Index::Zero(), ihi = Index::Zero();
  g.index(lo, ilo);
  g.index(hi, ihi);
  // Every cell is tested and the most severe failure reported, so the reason does not
  // depend on the scan order.
  double sum = 0.0;
  int count = 0;
  bool first = true;
  Reason worst = Reason::Ok;
  // Fast path: with no placement of this map near the foot, the cells are the base map's.
  bool near_object = false;
  for (const PredictedObject& o : objects_) {
    const Index origin = o.window_origin + placements_[o.first_placement + result.map].shift;
    near_object = near_object || (ilo.row < origin.row + o.window_rows && ihi.row >= origin.row &&
                                  ilo.col < origin.col + o.window_cols && ihi.col >= origin.col);
  }
  const auto test = [&](const Index& i) {
    CellState s;
    if (near_object) {
      s = cell(i, result.map);
    } else {
      const std::size_t off = geometry().offset(i);
      s.height = base_height_.data().data()[off];
      s.label = base_label_.data().data()[off];
      s.cls = base_class_.data().data()[off];
      s.edge_distance = base_edge_.data().data()[off];
    }
    Reason r = Reason::Ok;
    if (s.cls == CellClass::Unknown) r = Reason::Unknown;
    else if (s.dynamic) r = Reason::Dynamic;
    else if (s.cls != CellClass::Planar) r = Reason::NotPlanar;
    else if (!first && s.label != result.label) r = Reason::MixedSegments;
    else if (s.edge_distance < edge_margin) r = Reason::NearEdge;
    if (first && s.cls == CellClass::Planar) result.label = s.label, first = false;
    if (r != Reason::Ok && (worst == Reason::Ok || r < worst)) worst = r;
    sum += s.height;
    ++count;
  };
  forEachCellIn(g, foot, test);
  if (count == 0) {  // a foot smaller than a cell: its centre cell decides
    Index i;
    g.index(foot.centre, i);
    test(i);
  }
  result.reason = worst;
  if (!result.ok()) return result;
  result.height = static_cast<float>(sum / count);
  return result;
}

std::uint64_t PredictionMapSet::mapMask(double t1, double t2) const {
  if (std::isnan(t1) || std::isnan(t2) || t2 < t1)
    throw Error("PredictionMapSet: the interval [" + std::to_string(t1) + ", " + std::to_string(t2) +
                "] is not an interval");
  const int last = maps_ - 1;
  const auto clampIndex = [&](double x) {
    return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(std::max(last, 0))));
  };
  const int k1 = clampIndex(std::floor((t1 - t0_) / dt_));
  const int k2 = clampIndex(std::ceil((t2 - t0_) / dt_));
  const std::uint64_t upto = k2 >= 63 ? ~std::uint64_t{0} : (std::uint64_t{1} << (k2 + 1)) - 1;
  return upto & ~((std::uint64_t{1} << k1) - 1);
}

bool PredictionMapSet::isFree(const Position& p, double t1, double t2) const {
  const std::uint64_t mask = mapMask(t1, t2);  // validates the interval
  Index i;
  if (!geometry().index(p, i)) return true;
  return (occupancy_(i) & mask) == 0;
}

bool PredictionMapSet::occupiedInterval(const Position& p, double& first, double& last) const {
  Index i;
  if (!geometry().index(p, i)) return false;
  const std::uint64_t bits = occupancy_(i);
  if (bits == 0) return false;
  first = mapTime(__builtin_ctzll(bits));
  last = mapTime(63 - __builtin_clzll(bits));
  return true;
}

void PredictionMapSet::materialize(int k, HeightGrid* height, ClassGrid* classes,
                                   DistanceGrid* edge_distance, LabelGrid* labels) const {
  if (k < 0 || k >= maps_) detail::throwInvalid("PredictionMapSet::materialize", "k", k, "is not a map index");
  if (height) *height = base_height_;
  if (classes) *classes = base_class_;
  if (edge_distance) *edge_distance = base_edge_;
  if (labels) *labels = base_label_;
  // Only the cells under the objects' windows can differ from the base map.
  for (const PredictedObject& o : objects_) {
    const Placement& pl = placements_[o.first_placement + k];
    const Index origin = o.window_origin + pl.shift;
    for (int r = std::max(0, origin.row); r < std::min(geometry().rows(), origin.row + o.window_rows); ++r)
      for (int c = std::max(0, origin.col); c < std::min(geometry().cols(), origin.col + o.window_cols); ++c) {
        const CellState s = cell(Index(r, c), k);
        if (height) (*height)(r, c) = s.height;
        if (classes) (*classes)(r, c) = s.cls;
        if (edge_distance) (*edge_distance)(r, c) = s.edge_distance;
        if (labels) (*labels)(r, c) = s.label;
      }
  }
}

std::size_t PredictionMapSet::memoryBytes() const {
  const std::size_t cells = geometry().size();
  return sizeof(*this) +
         cells * (sizeof(float) + sizeof(std::uint32_t) + sizeof(CellClass) + sizeof(float) +
                  sizeof(std::uint64_t)) +
         objects_.capacity() * sizeof(PredictedObject) + placements_.capacity() * sizeof(Placement) +
         (window_distance_.capacity() + window_height_.capacity()) * sizeof(float);
}

}  // namespace predmap
