#include <predmap/common/error.h>
#include <predmap/planning/foothold.h>

#include <cmath>

namespace predmap {

FootholdResult checkFoothold(const PredictionMapSet& maps, const Sole& sole, double t,
                             float edge_margin) {
  using Reason = FootholdResult::Reason;
  using CellState = PredictionMapSet::CellState;
  if (!(edge_margin >= 0.f) || edge_margin > maps.inflationRadius() + 1e-6f)
    detail::throwInvalid("checkFoothold", "edge_margin", edge_margin,
                         "must be in [0, the inflation radius] (edge distances are capped there)");
  FootholdResult result;
  result.map = maps.mapIndex(t).index;
  const GridGeometry& g = maps.geometry();
  // The corners: all in the map, and their bounding box for the fast path's overlap test.
  Position lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const Position& corner : sole.corners()) {
    Index unused;
    if (!g.index(corner, unused)) {
      result.reason = Reason::OutsideMap;
      return result;
    }
    lo = lo.cwiseMin(corner), hi = hi.cwiseMax(corner);
  }
  Index ilo, ihi;
  g.index(lo, ilo);
  g.index(hi, ihi);
  // Fast path: with no placement of this map near the sole, the cells are the base map's.
  const bool near_object = maps.placementsTouch(ilo, ihi, result.map);
  double sum = 0.0;
  int count = 0;
  bool first = true;
  Reason worst = Reason::Ok;
  const auto test = [&](const Index& i) {
    const CellState s = near_object ? maps.cell(i, result.map) : maps.baseCell(i);
    Reason r = Reason::Ok;
    if (s.cls == CellClass::Unknown)
      r = Reason::Unknown;
    else if (s.dynamic)
      r = Reason::Dynamic;
    else if (s.cls != CellClass::Planar)
      r = Reason::NotPlanar;
    else if (!first && s.label != result.label)
      r = Reason::MixedSegments;
    else if (s.edge_distance < edge_margin)
      r = Reason::NearEdge;
    if (first && s.cls == CellClass::Planar) result.label = s.label, first = false;
    if (r != Reason::Ok && (worst == Reason::Ok || r < worst)) worst = r;
    sum += s.height;
    ++count;
  };
  forEachCellIn(g, sole, test);
  if (count == 0) {  // a sole smaller than a cell: its centre cell decides
    Index i;
    g.index(sole.centre, i);
    test(i);
  }
  result.reason = worst;
  if (!result.ok()) return result;
  result.height = static_cast<float>(sum / count);
  return result;
}

}  // namespace predmap
