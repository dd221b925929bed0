#include <predmap/common/error.h>
#include <predmap/prediction/prediction_map_builder.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace predmap {

void PredictionMapBuilder::setParameters(const Parameters& p) {
  const char* w = "PredictionMapBuilder";
  if (p.maps < 0 || p.maps >= PredictionMapSet::kMaxMaps)
    detail::throwInvalid(w, "maps", p.maps, "must be in [0, 63] (one occupancy bit per map)");
  if (!(p.time_step >= PredictionMapSet::kMinTimeStep) ||
      !(p.time_step <= PredictionMapSet::kMaxTimeStep))
    detail::throwInvalid(w, "time_step", p.time_step, "must be in [0.001, 60] s");
  if (!(p.inflation_radius >= 0.f) || !std::isfinite(p.inflation_radius) ||
      p.inflation_radius > 10.f)
    detail::throwInvalid(w, "inflation_radius", p.inflation_radius, "must be in [0, 10] m");
  if (!(p.uncertainty_scale >= 0.f) || !std::isfinite(p.uncertainty_scale))
    detail::throwInvalid(w, "uncertainty_scale", p.uncertainty_scale, "must be finite and >= 0");
  if (!(p.max_growth >= 0.f) || !std::isfinite(p.max_growth) || p.max_growth > 10.f)
    detail::throwInvalid(w, "max_growth", p.max_growth, "must be in [0, 10] m");
  if (!(p.attach_tolerance >= 0.f) || !std::isfinite(p.attach_tolerance))
    detail::throwInvalid(w, "attach_tolerance", p.attach_tolerance, "must be finite and >= 0");
  if (p.predict_unseen_frames < 0)
    detail::throwInvalid(w, "predict_unseen_frames", p.predict_unseen_frames, "must be >= 0");
  if (!(p.early_stop_sigmas >= 0.f && p.early_stop_sigmas <= 10.f))
    detail::throwInvalid(w, "early_stop_sigmas", p.early_stop_sigmas, "must be in [0, 10]");
  params_ = p;
}

void PredictionMapBuilder::checkGrid(const Parameters& p, const GridGeometry& g) {
  // The edge transform and the footprint windows cost O(radius in cells) per cell: bound
  // them so that no resolution makes one cycle take minutes.
  const double res = g.resolution();
  if (p.inflation_radius / res > kMaxRadiusCells || p.max_growth / res > kMaxRadiusCells) {
    std::ostringstream s;
    s << "PredictionMapBuilder: inflation_radius = " << p.inflation_radius
      << " m and max_growth = " << p.max_growth << " m must each span at most " << kMaxRadiusCells
      << " cells of the grid's resolution " << res << " m";
    throw Error(s.str());
  }
}

namespace {

bool predicted(const Track& t, int predict_unseen_frames) {
  return t.model.dynamic() && t.unseen <= predict_unseen_frames;
}

// The support plane's height at p, or NaN without a usable plane (no support, or a
// vertical or undefined plane).
float supportHeight(const Segment* support, const Position& p) {
  if (!support || !(support->plane[2] > 0.f)) return HeightGrid::kUnknown;
  return -(support->plane[0] * p.x() + support->plane[1] * p.y() + support->plane[3]) /
         support->plane[2];
}

}  // namespace

void PredictionMapBuilder::build(const HeightGrid& grid, const SegmentationResult& seg,
                                 const std::vector<Track>& tracks, const HeightGrid* raster,
                                 double stamp, PredictionMapSet& out) {
  const GridGeometry& g = grid.geometry();
  if (seg.labels.geometry() != g || seg.classes.geometry() != g)
    throw Error("PredictionMapBuilder::build: the segmentation's grid is not the height grid's");
  if (raster && raster->geometry() != g)
    throw Error(
        "PredictionMapBuilder::build: the global map raster's grid is not the height grid's");
  if (!std::isfinite(stamp))
    detail::throwInvalid("PredictionMapBuilder::build", "stamp", stamp, "must be finite");
  checkGrid(params_, g);
  PredictionMapSet::Data d = out.release();  // its storage, refilled
  d.t0 = stamp;
  d.dt = params_.time_step;
  d.maps = params_.maps + 1;
  d.inflation_radius = params_.inflation_radius;
  // Layer assignment keeps the set's storage when the size is unchanged.
  d.base_height = grid;
  d.base_label = seg.labels;
  d.base_class = seg.classes;
  const Segment* support = seg.largestPlanar();
  for (const Track& t : tracks)
    if (predicted(t, params_.predict_unseen_frames) && t.unseen == 0)
      removeObject(t.last, raster, support, d);
  edt_.compute(d.base_label, params_.inflation_radius, d.base_edge);
  d.objects.clear();
  d.placements.clear();
  d.window_distance.clear();
  d.window_height.clear();
  for (const Track& t : tracks)
    if (predicted(t, params_.predict_unseen_frames)) addTemplate(t, support, stamp, d);
  markOccupancy(d);
  out.assign(std::move(d));
}

void PredictionMapBuilder::removeObject(const Object& o, const HeightGrid* raster,
                                        const Segment* support, PredictionMapSet::Data& out) const {
  const GridGeometry& g = out.base_height.geometry();
  for (const Object::Cell& cell : o.cells) {
    const Index i = o.cell + Index(cell.dr, cell.dc);
    if (!g.contains(i)) continue;
    const float on_support = supportHeight(support, g.cellCentre(i));
    float h = raster ? (*raster)(i) : HeightGrid::kUnknown;
    if (!std::isfinite(h) && params_.fill_from_support) h = on_support;
    out.base_height(i) = h;
    if (!std::isfinite(h)) {
      out.base_label(i) = 0;
      out.base_class(i) = CellClass::Unknown;
    } else if (std::abs(h - on_support) <=
               params_.attach_tolerance) {  // false without a plane (NaN)
      out.base_label(i) = support->id;
      out.base_class(i) = CellClass::Planar;
    } else {
      out.base_label(i) = PredictionMapSet::kFilledLabel;
      out.base_class(i) = CellClass::NonPlanar;
    }
  }
}

void PredictionMapBuilder::addTemplate(const Track& t, const Segment* support, double stamp,
                                       PredictionMapSet::Data& out) {
  const Object& o = t.last;
  const MotionModel& m = t.model;
  const GridGeometry& g = out.base_height.geometry();
  const float res = g.resolution();
  // The footprint: the object's cells above its support. Its segments also hold the ring of
  // floor cells around it (their 3x3 normals see the object's side); those are floor, and
  // the edge distance keeps feet off them anyway.
  footprint_.clear();
  for (const Object::Cell& c : o.cells) {
    const Position p = g.cellCentre(o.cell + Index(c.dr, c.dc));
    // Without a plane every cell counts (NaN compares false, so test the negation).
    if (!(c.h - supportHeight(support, p) <= params_.attach_tolerance)) footprint_.push_back(c);
  }
  if (footprint_.empty()) return;
  // Placements first: the largest growth sets the template's margin.
  PredictionMapSet::PredictedObject po;
  po.track_id = t.id;
  po.model = m;
  po.centroid = o.centroid;
  po.first_placement = out.placements.size();
  addPlacements(m, o, stamp, -1, out);
  float max_growth_cells = 0.f;
  for (std::size_t k = po.first_placement; k < out.placements.size(); ++k)
    max_growth_cells = std::max(max_growth_cells, out.placements[k].growth_cells);
  // The template window: the footprint's bounding box plus the largest growth, the
  // inflation radius and a cell of slack, so that distances at its rim never matter.
  Index lo(footprint_[0].dr, footprint_[0].dc), hi = lo;
  po.top = -INFINITY;
  for (const Object::Cell& c : footprint_) {
    lo = lo.min(Index(c.dr, c.dc)), hi = hi.max(Index(c.dr, c.dc));
    po.top = std::max(po.top, c.h);
  }
  const int margin = static_cast<int>(std::ceil(max_growth_cells)) +
                     static_cast<int>(std::ceil(params_.inflation_radius / res)) + 2;
  po.window_rows = hi.row - lo.row + 1 + 2 * margin;
  po.window_cols = hi.col - lo.col + 1 + 2 * margin;
  po.window_origin = o.cell + lo - margin;
  po.window_offset = out.window_distance.size();
  const std::size_t n = static_cast<std::size_t>(po.window_rows) * po.window_cols;
  seeds_.assign(n, 0);
  out.window_height.resize(po.window_offset + n, HeightGrid::kUnknown);
  for (const Object::Cell& c : footprint_) {
    const std::size_t local = static_cast<std::size_t>(c.dr - lo.row + margin) * po.window_cols +
                              (c.dc - lo.col + margin);
    seeds_[local] = 1;
    float& h = out.window_height[po.window_offset + local];
    h = std::isnan(h) ? c.h : std::max(h, c.h);
  }
  out.window_distance.resize(po.window_offset + n);
  edt_.compute(seeds_.data(), po.window_rows, po.window_cols, margin,
               out.window_distance.data() + po.window_offset);
  out.objects.push_back(po);
  MotionModel early;
  if (!earlyStop(m, early)) return;
  // The hypothesis shares the template; it is kept only where it leaves the nominal
  // placement's growth (else it adds nothing but work for every query).
  const std::size_t first = out.placements.size();
  addPlacements(early, o, stamp, static_cast<std::ptrdiff_t>(po.first_placement), out);
  bool beyond = false;
  for (int k = 0; k < out.maps && !beyond; ++k) {
    const PredictionMapSet::Placement& a = out.placements[po.first_placement + k];
    const PredictionMapSet::Placement& b = out.placements[first + k];
    const Index d = a.shift - b.shift;
    beyond =
        std::hypot(static_cast<float>(d.row), static_cast<float>(d.col)) > a.growth_cells + 1.f;
  }
  if (!beyond) {
    out.placements.resize(first);
    return;
  }
  PredictionMapSet::PredictedObject hedge = po;
  hedge.model = early;
  hedge.first_placement = first;
  out.objects.push_back(hedge);
}

bool PredictionMapBuilder::earlyStop(const MotionModel& m, MotionModel& early) const {
  if (!(params_.early_stop_sigmas > 0.f) || !(params_.uncertainty_scale > 0.f)) return false;
  // A passive object never speeds up by itself: a fit that has it coast or accelerate (the
  // view's bias: a ball whose seen part grows) is hedged from coasting on.
  if (m.kind != MotionModel::Kind::Parabolic || m.physics == MotionModel::Physics::None ||
      !(m.initial_speed > 0.0))
    return false;
  // The standard error of the quadratic term (the prior's, for a short track).
  const double se = m.sigma_along * std::sqrt(std::max(0.0, m.inv_normal(0, 0)));
  if (!(se > 0.0) || !std::isfinite(se)) return false;
  early = m;
  early.half_acceleration = std::min(m.half_acceleration, 0.0) - params_.early_stop_sigmas * se;
  early.stop_tau = -early.initial_speed / (2.0 * early.half_acceleration);
  return true;
}

void PredictionMapBuilder::addPlacements(const MotionModel& m, const Object& o, double stamp,
                                         std::ptrdiff_t growths_from,
                                         PredictionMapSet::Data& out) const {
  const float res = out.base_height.geometry().resolution();
  const Eigen::Vector2f seen_at = m.predict(m.t_ref);
  for (int k = 0; k < out.maps; ++k) {
    const double tk = stamp + k * params_.time_step;
    PredictionMapSet::Placement pl;
    const Eigen::Vector2f disp = m.predict(tk) - seen_at;
    pl.position = o.centroid.head<2>() + disp;
    pl.shift = Index(static_cast<int>(std::lround(disp.y() / res)),
                     static_cast<int>(std::lround(disp.x() / res)));
    if (growths_from >= 0) {  // an index, not a pointer: push_back may move the placements
      const PredictionMapSet::Placement& g = out.placements[growths_from + k];
      pl.growth = g.growth, pl.growth_cells = g.growth_cells;
    } else {
      const float u = params_.uncertainty_scale * m.uncertainty(tk);
      pl.growth = std::isfinite(u) ? std::min(u, params_.max_growth) : params_.max_growth;
      pl.growth_cells = pl.growth / res;
    }
    out.placements.push_back(pl);
  }
}

void PredictionMapBuilder::markOccupancy(PredictionMapSet::Data& out) const {
  const GridGeometry& g = out.base_height.geometry();
  out.occupancy.reset(g, 0);
  // Only cells within the growth of the footprint can be covered: skip the margin.
  const int skip = static_cast<int>(std::ceil(params_.inflation_radius / g.resolution())) + 1;
  const auto same = [](const PredictionMapSet::Placement& a, const PredictionMapSet::Placement& b) {
    return a.shift == b.shift && a.growth_cells == b.growth_cells;
  };
  for (std::size_t j = 0; j < out.objects.size(); ++j) {
    const PredictionMapSet::PredictedObject& o = out.objects[j];
    const PredictionMapSet::Placement* pls = out.placements.data() + o.first_placement;
    // An early-stop entry shares its nominal entry's template (it follows it): where the
    // two placements are the same, its cells are marked already.
    const PredictionMapSet::Placement* nominal =
        j > 0 && out.objects[j - 1].window_offset == o.window_offset
            ? out.placements.data() + out.objects[j - 1].first_placement
            : nullptr;
    for (int k = 0; k < out.maps;) {
      // The maps from k on with the same placement (an object at rest, its growth at the
      // cap) share one pass over the window.
      std::uint64_t bits = 0;
      int e = k;
      for (; e < out.maps && same(pls[e], pls[k]); ++e)
        if (!nominal || !same(nominal[e], pls[e])) bits |= std::uint64_t{1} << e;
      const PredictionMapSet::Placement& pl = pls[k];
      k = e;
      if (!bits) continue;
      const Index origin = o.window_origin + pl.shift;
      const int r0 = std::max(skip, -origin.row),
                r1 = std::min(o.window_rows - skip, g.rows() - origin.row);
      const int c0 = std::max(skip, -origin.col),
                c1 = std::min(o.window_cols - skip, g.cols() - origin.col);
      for (int r = r0; r < r1; ++r) {
        const float* d = out.window_distance.data() + o.window_offset +
                         static_cast<std::size_t>(r) * o.window_cols;
        std::uint64_t* occ = out.occupancy.row(origin.row + r) + origin.col;
        for (int c = c0; c < c1; ++c) occ[c] |= d[c] <= pl.growth_cells ? bits : 0u;
      }
    }
  }
}

}  // namespace predmap
