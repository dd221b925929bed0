#include <predmap/grid/oriented_rectangle.h>
#include <predmap/planning/foothold.h>
#include <predmap/planning/step_validator.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace predmap {

void StepValidator::AreaCount::build(const GridGeometry& g,
                                     const std::vector<std::uint8_t>& flags) {
  cols = g.cols() + 1;
  sum.assign(static_cast<std::size_t>(g.rows() + 1) * cols, 0);
  for (int r = 0; r < g.rows(); ++r) {
    // Row r + 1 is row r's plus the running sum along this row.
    const std::uint8_t* f = flags.data() + static_cast<std::size_t>(r) * g.cols();
    const int* above = sum.data() + static_cast<std::size_t>(r) * cols;
    int* out = sum.data() + static_cast<std::size_t>(r + 1) * cols;
    int run = 0;
    for (int c = 0; c < g.cols(); ++c) {
      run += f[c];
      out[c + 1] = above[c + 1] + run;
    }
  }
}

int StepValidator::AreaCount::count(int r0, int c0, int r1, int c1) const {
  return sum[(r1 + 1) * cols + c1 + 1] - sum[r0 * cols + c1 + 1] - sum[(r1 + 1) * cols + c0] +
         sum[r0 * cols + c0];
}

bool StepValidator::AreaCount::any(const GridGeometry& g, const Position& lo,
                                   const Position& hi) const {
  const float res = g.resolution();
  const int c0 = std::max(0, static_cast<int>(std::floor((lo.x() - g.origin().x()) / res)));
  const int r0 = std::max(0, static_cast<int>(std::floor((lo.y() - g.origin().y()) / res)));
  const int c1 =
      std::min(g.cols() - 1, static_cast<int>(std::floor((hi.x() - g.origin().x()) / res)));
  const int r1 =
      std::min(g.rows() - 1, static_cast<int>(std::floor((hi.y() - g.origin().y()) / res)));
  return r0 <= r1 && c0 <= c1 && count(r0, c0, r1, c1) > 0;
}

void StepValidator::prepare(const PredictionMapSet& maps, const RobotModel& robot,
                            float edge_margin, bool predict) {
  maps_ = &maps;
  robot_ = robot;
  edge_margin_ = edge_margin;
  margin_ = std::min(edge_margin, maps.inflationRadius());
  predict_ = predict;
  const GridGeometry& g = maps.geometry();
  const float* h = maps.baseHeights().data().data();
  float lowest = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < g.size(); ++i)
    if (std::isfinite(h[i])) lowest = std::min(lowest, h[i]);
  // A swing's clearance is at least the lowest height plus max_step_height: cells below
  // that never block one.
  const float low = lowest + robot.max_step_height;
  flags_.resize(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) flags_[i] = std::isfinite(h[i]) && h[i] > low;
  tall_.build(g, flags_);
  const std::uint64_t bits = predict ? ~std::uint64_t{0} : 1u;
  const std::uint64_t* occupancy = maps.occupancyLayer().data().data();
  for (std::size_t i = 0; i < g.size(); ++i) flags_[i] = (occupancy[i] & bits) != 0;
  occupied_.build(g, flags_);
}

// The four corners of the sole (half a cell inside, so they are the corner cells): the
// same segment as the centre, planar, off the edges.
bool StepValidator::cornersFit(const Footstep& landing, const PredictionMapSet::CellState& centre,
                               double t) const {
  const float res = maps_->geometry().resolution();
  const float ca = std::cos(landing.yaw), sa = std::sin(landing.yaw);
  for (const float u : {-0.5f, 0.5f})
    for (const float v : {-0.5f, 0.5f}) {
      const float lu = u * robot_.foot_length - (u > 0 ? 1.f : -1.f) * 0.5f * res;
      const float lv = v * robot_.foot_width - (v > 0 ? 1.f : -1.f) * 0.5f * res;
      const auto k =
          maps_->at(Position(landing.x + ca * lu - sa * lv, landing.y + sa * lu + ca * lv), t);
      if (!(k.cls == CellClass::Planar && !k.dynamic && k.label == centre.label &&
            k.edge_distance >= margin_))
        return false;
    }
  return true;
}

bool StepValidator::accept(const Footstep& stance, const Footstep& swing_from, Footstep& landing,
                           double t_lift, double t_land, Lift lift) const {
  const double t = mapTime(t_land);
  // Cheap rejection first: the centre cell alone fails most candidates; then the corners,
  // then the whole sole.
  const auto centre = maps_->at(Position(landing.x, landing.y), t);
  if (centre.cls != CellClass::Planar || centre.dynamic || centre.edge_distance < margin_)
    return false;
  if (!cornersFit(landing, centre, t)) return false;
  const auto r =
      checkFoothold(*maps_, Sole(Position(landing.x, landing.y), landing.yaw, robot_), t, margin_);
  if (!r.ok() || std::abs(r.height - stance.z) > robot_.max_step_height) return false;
  landing.z = r.height;
  return standClear(landing, t_land, t_land + robot_.step_duration) &&
         swingClear(swing_from, landing, stance.z, t_lift, t_land, lift);
}

bool StepValidator::walkHolds(Footstep left, Footstep right, const Footstep* first,
                              const Footstep* last, double shift, std::vector<Footstep>* out,
                              Lift lift) const {
  if (out) out->clear();
  Lift lifts[2] = {lift, lift};  // left, right: until a side's first step
  for (const Footstep* step = first; step != last; ++step) {
    Footstep landing = *step;
    landing.time += shift;
    const bool is_left = landing.foot == Foot::Left;
    if (!accept(is_left ? right : left, is_left ? left : right, landing,
                landing.time - robot_.step_duration, landing.time, lifts[is_left ? 0 : 1]))
      return false;
    lifts[is_left ? 0 : 1] = Lift::Planned;
    (is_left ? left : right) = landing;
    if (out) out->push_back(landing);
  }
  return true;
}

bool StepValidator::swingClear(const Footstep& from, const Footstep& to, float stance_z,
                               double t_lift, double t_land, Lift lift) const {
  const PredictionMapSet& maps = *maps_;
  const GridGeometry& g = maps.geometry();
  const float top = std::max({from.z, to.z, stance_z}) + robot_.max_step_height;
  // Dynamic objects during the whole swing, from the occupancy bits of the bracketing maps
  // (in static mode: the current map only).
  const std::uint64_t mask = predict_ ? maps.mapMask(t_lift, t_land) : std::uint64_t{1};
  const Eigen::Vector2f a(from.x, from.y), b(to.x, to.y);
  // Nothing tall and nothing predicted anywhere near the swept area: clear.
  {
    const float reach =
        0.5f * std::hypot(robot_.foot_length, robot_.foot_width) + edge_margin_ + g.resolution();
    const Eigen::Vector2f lo = a.cwiseMin(b).array() - reach, hi = a.cwiseMax(b).array() + reach;
    if (!tall_.any(g, lo, hi) && !occupied_.any(g, lo, hi)) return true;
  }
  // The cells the sole, grown by edge_margin (the map is a grid, and an obstacle's outline
  // is only known to a cell) and by half a cell (the cells it touches), sweeps from a to b:
  // the hull of the two placements. A turning foot's corners bulge out of that hull by at
  // most r (1 - cos(dyaw / 2)): 2 mm for one turn (0.3 rad), 7 mm for two, inside the 3 cm
  // growth. A foot lifting from where the robot stands: see the class comment.
  const float grow = edge_margin_ + 0.5f * g.resolution();
  if (sweepClear(from, grow, to, grow, top, mask, false)) return true;
  return lift == Lift::Standing &&
         sweepClear(from, 0.5f * g.resolution(), to, grow, top, mask, true);
}

bool StepValidator::sweepClear(const Footstep& from, float from_grow, const Footstep& to,
                               float to_grow, float top, std::uint64_t mask, bool standing) const {
  const PredictionMapSet& maps = *maps_;
  const GridGeometry& g = maps.geometry();
  const OrientedRectangle start = Sole(Position(from.x, from.y), from.yaw, robot_).grown(from_grow);
  const OrientedRectangle end = Sole(Position(to.x, to.y), to.yaw, robot_).grown(to_grow);
  if (!start.insideOf(g) || !end.insideOf(g))
    return false;  // out of the map: anything may be there
  Position corners[8];
  std::copy_n(start.corners().begin(), 4, corners);
  std::copy_n(end.corners().begin(), 4, corners + 4);
  // Per row of the swept area, the prefix sums answer for the whole interval at once: only
  // rows holding a tall or a predicted cell are looked at cell by cell.
  const float* heights = maps.baseHeights().data().data();
  bool clear = true;
  forEachRowSpanInHull(g, corners, 8, [&](int row, int c0, int c1) {
    const bool tall = tall_.count(row, c0, row, c1) > 0,
               occupied = occupied_.count(row, c0, row, c1) > 0;
    for (int c = c0; c <= c1 && (tall || occupied); ++c) {
      const Index i(row, c);
      const float z = heights[g.offset(i)];
      if ((occupied && (maps.occupancy(i) & mask)) ||
          (tall && std::isfinite(z) && z > top && !(standing && start.contains(g.cellCentre(i)))))
        return clear = false;
    }
    return true;
  });
  return clear;
}

bool StepValidator::standClear(const Footstep& foot, double t_land, double t_lift) const {
  if (!predict_) return true;  // the current map's foothold check suffices
  const PredictionMapSet& maps = *maps_;
  const GridGeometry& g = maps.geometry();
  const float reach = 0.5f * std::hypot(robot_.foot_length, robot_.foot_width) + g.resolution();
  const Eigen::Vector2f c(foot.x, foot.y);
  if (!occupied_.any(g, c.array() - reach, c.array() + reach)) return true;
  const std::uint64_t mask = maps.mapMask(t_land, t_lift);
  // The cells the sole touches.
  const OrientedRectangle sole =
      Sole(Position(foot.x, foot.y), foot.yaw, robot_).grown(0.5f * g.resolution());
  bool clear = true;
  forEachCellIn(g, sole, [&](const Index& i) { return clear = !(maps.occupancy(i) & mask); });
  return clear;
}

}  // namespace predmap
