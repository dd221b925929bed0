#include <predmap/common/error.h>
#include <predmap/planning/foothold.h>

#include <algorithm>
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
  const auto judge = [&](CellClass cls, std::uint32_t label, float edge, float height,
                         bool dynamic) {
    Reason r = Reason::Ok;
    if (cls == CellClass::Unknown)
      r = Reason::Unknown;
    else if (dynamic)
      r = Reason::Dynamic;
    else if (cls != CellClass::Planar)
      r = Reason::NotPlanar;
    else if (!first && label != result.label)
      r = Reason::MixedSegments;
    else if (edge < edge_margin)
      r = Reason::NearEdge;
    if (first && cls == CellClass::Planar) result.label = label, first = false;
    if (r != Reason::Ok && (worst == Reason::Ok || r < worst)) worst = r;
    sum += height;
    ++count;
  };
  if (near_object) {
    // Row spans of cell states with the predicted objects of the map applied, in chunks.
    constexpr int kChunk = 64;
    CellState states[kChunk];
    forEachRowSpanIn(g, sole, [&](int row, int c0, int c1) {
      for (int a = c0; a <= c1; a += kChunk) {
        const int b = std::min(c1, a + kChunk - 1);
        maps.rowSpan(row, a, b, result.map, states);
        for (int c = a; c <= b; ++c) {
          const CellState& s = states[c - a];
          judge(s.cls, s.label, s.edge_distance, s.height, s.dynamic);
        }
      }
    });
  } else {
    // The base map's layers, one row span at a time (the common case: no predicted object
    // near the sole): the same cells in the same order as the cell walk.
    const ClassGrid& classes = maps.baseClasses();
    const LabelGrid& labels = maps.baseLabels();
    const DistanceGrid& edges = maps.baseEdgeDistance();
    const HeightGrid& heights = maps.baseHeights();
    forEachRowSpanIn(g, sole, [&](int row, int c0, int c1) {
      const CellClass* k = classes.row(row);
      const std::uint32_t* l = labels.row(row);
      const float* e = edges.row(row);
      const float* h = heights.row(row);
      for (int c = c0; c <= c1; ++c) judge(k[c], l[c], e[c], h[c], false);
    });
  }
  if (count == 0) {  // a sole smaller than a cell: its centre cell decides
    Index i;
    g.index(sole.centre, i);
    const CellState s = maps.cell(i, result.map);
    judge(s.cls, s.label, s.edge_distance, s.height, s.dynamic);
  }
  result.reason = worst;
  if (!result.ok()) return result;
  result.height = static_cast<float>(sum / count);
  return result;
}

}  // namespace predmap
