#include <predmap/common/error.h>
#include <predmap/planning/footstep_planner.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <queue>
#include <tuple>
#include <unordered_set>

namespace predmap {

namespace {

constexpr int kYawBins = 16;          // closed-set resolution of the stance yaw
constexpr float kStateCell = 0.04f;   // ... and of its position, m
constexpr float kOctileExcess = 1.0824f;  // octile over Euclidean distance, at worst

// Into [-pi, pi); the search's angles stay within a few turns, so a loop beats atan2.
float wrapAngle(float a) {
  const float two_pi = 2.f * static_cast<float>(M_PI);
  while (a >= static_cast<float>(M_PI)) a -= two_pi;
  while (a < -static_cast<float>(M_PI)) a += two_pi;
  return a;
}

// The foot rectangle of a placement.
Sole footRect(const Footstep& f, const FootstepPlanner::Parameters& p) {
  return Sole(Position(f.x, f.y), f.yaw, p.robot);
}

}  // namespace

std::vector<FootstepPlanner::Action> FootstepPlanner::defaultActions(const Parameters& p) {
  // Forward steps up to the longest, a short back step, stepping in place (waiting one
  // step's time, so the robot can let an object pass), narrower and wider steps (sideways
  // motion without turning: it made the gap scene's search 5x shorter) and turns towards
  // and away from the swing side. Cost: one per step plus small penalties that prefer
  // straight, forward walking. The feet never overlap: the narrowest stance leaves 2 cm.
  std::vector<Action> a;
  const float L = p.robot.max_step_length;
  for (const float dx : {-0.1f, 0.f, 0.35f * L, 0.7f * L, 0.85f * L, L})
    for (const float dy : {-0.05f, 0.f, 0.1f, 0.2f})
      for (const float dyaw : {0.f, 0.3f, -0.15f}) {
        float cost = 1.f + 0.5f * std::abs(dyaw) + (dx < 0.f ? 0.3f : 0.f) + (dy > 0.f ? 0.05f : 0.f);
        if (dx == 0.f && dy == 0.f && dyaw == 0.f) cost = 1.1f;  // waiting
        a.push_back({dx, dy, dyaw, cost});
      }
  return a;
}

void FootstepPlanner::setParameters(const Parameters& p) {
  const char* w = "FootstepPlanner";
  const auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) detail::throwInvalid(w, name, v, "must be finite and > 0");
  };
  positive("robot.foot_length", p.robot.foot_length);
  positive("robot.foot_width", p.robot.foot_width);
  positive("robot.stance_width", p.robot.stance_width);
  positive("robot.max_step_length", p.robot.max_step_length);
  positive("robot.max_step_height", p.robot.max_step_height);
  positive("robot.step_duration", p.robot.step_duration);
  positive("goal_tolerance", p.goal_tolerance);
  positive("time_budget_ms", p.time_budget_ms);
  if (!(p.initial_weight >= 1.f) || !std::isfinite(p.initial_weight))
    detail::throwInvalid(w, "initial_weight", p.initial_weight, "must be finite and >= 1");
  if (!(p.heuristic_weight >= 1.f) || !std::isfinite(p.heuristic_weight))
    detail::throwInvalid(w, "heuristic_weight", p.heuristic_weight, "must be finite and >= 1");
  if (p.max_expansions <= 0) detail::throwInvalid(w, "max_expansions", p.max_expansions, "must be > 0");
  if (!(p.edge_margin >= 0.f) || !std::isfinite(p.edge_margin))
    detail::throwInvalid(w, "edge_margin", p.edge_margin, "must be finite and >= 0");
  for (const Action& a : p.actions)
    if (!std::isfinite(a.dx) || !std::isfinite(a.dy) || !std::isfinite(a.dyaw) || !(a.cost >= 1.f))
      throw Error("FootstepPlanner: an action has a non-finite offset or a cost below 1 (the heuristic counts steps)");
  params_ = p;
  actions_ = p.actions.empty() ? defaultActions(p) : p.actions;
}

// Dijkstra from the goal over the base map: metres along 8-connected cells that a foot can
// stand on or swing over. A known cell more than max_step_height above its lowest known
// neighbour is a wall (the rim of a tall obstacle); everything else passes (unknown cells
// too: the heuristic must stay optimistic).
void FootstepPlanner::buildHeuristic(const PredictionMapSet& maps, const RobotPose& goal) {
  const GridGeometry& g = maps.geometry();
  const int rows = g.rows(), cols = g.cols();
  const HeightGrid& h = maps.baseHeights();
  std::vector<std::uint8_t> wall(g.size(), 0);
  // In Static mode the current map's dynamic objects are as permanent as walls to the
  // search, so the heuristic treats them so (no basin of states in front of them).
  // In Prediction mode, so are the objects of the last map (those predicted to come to
  // rest, like a ball stopping in a gap): a step taken late meets them where they rest. The
  // heuristic then guides the search around them (a weighted search is not admissible
  // anyway; an early passage is still found, at the price of more expansions).
  const std::uint64_t bit = params_.mode == Mode::Static ? 1u : std::uint64_t{1} << (maps.mapCount() - 1);
  for (std::size_t i = 0; i < g.size(); ++i)
    wall[i] = (maps.occupancy(Index(static_cast<int>(i) / cols, static_cast<int>(i) % cols)) & bit) != 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const float z = h(r, c);
      if (!std::isfinite(z)) continue;
      float lowest = z;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr >= 0 && rr < rows && cc >= 0 && cc < cols && std::isfinite(h(rr, cc))) lowest = std::min(lowest, h(rr, cc));
        }
      wall[g.offset(Index(r, c))] |= z - lowest > params_.robot.max_step_height;
    }
  // Dial's algorithm (a bucket queue) on integer costs 5 (straight) and 7 (diagonal): linear
  // in the cells, where a binary heap took 4 ms for 200 x 200. 7/5 is within 1% of sqrt(2);
  // the metric exceeds the Euclidean distance by at most 7.7%, inside kOctileExcess.
  constexpr int kStraight = 5, kDiagonal = 7, kBuckets = kDiagonal + 1;
  std::vector<int> dist(g.size(), std::numeric_limits<int>::max());
  std::vector<int> buckets[kBuckets];
  Index gi = Index::Zero();
  g.index(Position(goal.x, goal.y), gi);
  dist[g.offset(gi)] = 0;
  buckets[0].push_back(static_cast<int>(g.offset(gi)));
  std::size_t pending = 1;
  for (int d = 0; pending > 0; ++d) {
    std::vector<int>& bucket = buckets[d % kBuckets];
    for (std::size_t b = 0; b < bucket.size(); ++b) {  // costs >= 5: nothing joins this bucket now
      const int i = bucket[b];
      --pending;
      if (dist[i] != d) continue;  // a stale entry
      const int r = i / cols, c = i % cols;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if ((dr == 0 && dc == 0) || rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
          const int j = rr * cols + cc;
          if (wall[j]) continue;
          const int nd = d + (dr != 0 && dc != 0 ? kDiagonal : kStraight);
          if (nd < dist[j]) {
            dist[j] = nd;
            buckets[nd % kBuckets].push_back(j);
            ++pending;
          }
        }
    }
    bucket.clear();
  }
  heuristic_.resize(g.size());
  const float unit = g.resolution() / kStraight;
  for (std::size_t i = 0; i < g.size(); ++i)
    heuristic_[i] = dist[i] == std::numeric_limits<int>::max() ? std::numeric_limits<float>::infinity() : dist[i] * unit;
}

void FootstepPlanner::AreaCount::build(const GridGeometry& g, const std::function<bool(std::size_t)>& flag) {
  cols = g.cols() + 1;
  sum.assign(static_cast<std::size_t>(g.rows() + 1) * cols, 0);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c)
      sum[(r + 1) * cols + c + 1] = flag(static_cast<std::size_t>(r) * g.cols() + c) + sum[r * cols + c + 1] +
                                    sum[(r + 1) * cols + c] - sum[r * cols + c];
}

int FootstepPlanner::AreaCount::count(int r0, int c0, int r1, int c1) const {
  return sum[(r1 + 1) * cols + c1 + 1] - sum[r0 * cols + c1 + 1] - sum[(r1 + 1) * cols + c0] + sum[r0 * cols + c0];
}

void FootstepPlanner::buildAreaCounts(const PredictionMapSet& maps) {
  const GridGeometry& g = maps.geometry();
  const float* h = maps.baseHeights().data().data();
  float lowest = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < g.size(); ++i)
    if (std::isfinite(h[i])) lowest = std::min(lowest, h[i]);
  // A swing's clearance is at least the lowest height plus max_step_height: cells below
  // that never block one.
  const float low = lowest + params_.robot.max_step_height;
  tall_.build(g, [&](std::size_t i) { return std::isfinite(h[i]) && h[i] > low; });
  const std::uint64_t bits = params_.mode == Mode::Static ? 1u : ~std::uint64_t{0};
  occupied_.build(g, [&](std::size_t i) {
    return (maps.occupancy(Index(static_cast<int>(i / g.cols()), static_cast<int>(i % g.cols()))) & bits) != 0;
  });
}

bool FootstepPlanner::boxHas(const AreaCount& a, const GridGeometry& g, Eigen::Vector2f lo, Eigen::Vector2f hi) const {
  const float res = g.resolution();
  const int c0 = std::max(0, static_cast<int>(std::floor((lo.x() - g.origin().x()) / res)));
  const int r0 = std::max(0, static_cast<int>(std::floor((lo.y() - g.origin().y()) / res)));
  const int c1 = std::min(g.cols() - 1, static_cast<int>(std::floor((hi.x() - g.origin().x()) / res)));
  const int r1 = std::min(g.rows() - 1, static_cast<int>(std::floor((hi.y() - g.origin().y()) / res)));
  return r0 <= r1 && c0 <= c1 && a.count(r0, c0, r1, c1) > 0;
}

bool FootstepPlanner::swingClear(const PredictionMapSet& maps, const Footstep& from, const Footstep& to,
                                 float stance_z, double t_lift, double t_land) const {
  const GridGeometry& g = maps.geometry();
  const float top = std::max({from.z, to.z, stance_z}) + params_.robot.max_step_height;
  // Dynamic objects during the whole swing, from the occupancy bits of the bracketing maps
  // (in Static mode: the current map only).
  const std::uint64_t mask =
      params_.mode == Mode::Prediction ? maps.mapMask(t_lift, t_land) : std::uint64_t{1};
  const Eigen::Vector2f a(from.x, from.y), b(to.x, to.y);
  // Nothing tall and nothing predicted anywhere near the swept area: clear.
  {
    const float reach = 0.5f * std::hypot(params_.robot.foot_length, params_.robot.foot_width) + params_.edge_margin + g.resolution();
    const Eigen::Vector2f lo = a.cwiseMin(b).array() - reach, hi = a.cwiseMax(b).array() + reach;
    if (!boxHas(tall_, g, lo, hi) && !boxHas(occupied_, g, lo, hi)) return true;
  }
  // The cells the sole, grown by edge_margin (the map is a grid, and an obstacle's outline
  // is only known to a cell) and by half a cell (the cells it touches), sweeps from a to b:
  // the hull of the two placements. A turning foot's corners bulge out of that hull by at
  // most r (1 - cos(dyaw / 2)): 2 mm for one turn (0.3 rad), 7 mm for two, inside the 3 cm
  // growth.
  const float grow = params_.edge_margin + 0.5f * g.resolution();
  const OrientedRectangle start = Sole(a, from.yaw, params_.robot).grown(grow);
  const OrientedRectangle end = Sole(b, to.yaw, params_.robot).grown(grow);
  if (!start.insideOf(g) || !end.insideOf(g)) return false;  // out of the map: anything may be there
  Position corners[8];
  std::copy_n(start.corners().begin(), 4, corners);
  std::copy_n(end.corners().begin(), 4, corners + 4);
  // Per row of the swept area, the prefix sums answer for the whole interval at once: only
  // rows holding a tall or a predicted cell are looked at cell by cell.
  const float* heights = maps.baseHeights().data().data();
  bool clear = true;
  forEachRowSpanInHull(g, corners, 8, [&](int row, int c0, int c1) {
    const bool tall = tall_.count(row, c0, row, c1) > 0, occupied = occupied_.count(row, c0, row, c1) > 0;
    for (int c = c0; c <= c1 && (tall || occupied); ++c) {
      const Index i(row, c);
      const float z = heights[g.offset(i)];
      if ((occupied && (maps.occupancy(i) & mask)) || (tall && std::isfinite(z) && z > top)) return clear = false;
    }
    return true;
  });
  return clear;
}

// No predicted object reaches the foot's cells while it stands, [t_land, t_lift_next].
bool FootstepPlanner::standClear(const PredictionMapSet& maps, const Footstep& foot, double t_land,
                                 double t_lift) const {
  if (params_.mode != Mode::Prediction) return true;  // the current map's check suffices
  const GridGeometry& g = maps.geometry();
  const float reach = 0.5f * std::hypot(params_.robot.foot_length, params_.robot.foot_width) + g.resolution();
  const Eigen::Vector2f c(foot.x, foot.y);
  if (!boxHas(occupied_, g, c.array() - reach, c.array() + reach)) return true;
  const std::uint64_t mask = maps.mapMask(t_land, t_lift);
  // The cells the sole touches.
  const OrientedRectangle sole =
      Sole(Position(foot.x, foot.y), foot.yaw, params_.robot).grown(0.5f * g.resolution());
  bool clear = true;
  forEachCellIn(g, sole, [&](const Index& i) { return clear = !(maps.occupancy(i) & mask); });
  return clear;
}

struct FootstepPlanner::Node {
  Footstep stance, swing_from;  // the foot standing, and where the other one will lift from
  int parent = -1;
  int step = 0;  // steps taken: the stance foot landed at start_time + step * duration
  float g = 0.f;
};

std::pair<Footstep, Footstep> FootstepPlanner::feetAt(const RobotPose& pose, float stance_width, float z,
                                                     double time) {
  const float lx = -std::sin(pose.yaw) * 0.5f * stance_width, ly = std::cos(pose.yaw) * 0.5f * stance_width;
  return {Footstep{Foot::Left, pose.x + lx, pose.y + ly, z, pose.yaw, time},
          Footstep{Foot::Right, pose.x - lx, pose.y - ly, z, pose.yaw, time}};
}

Plan FootstepPlanner::plan(const PredictionMapSet::ConstPtr& maps, const RobotPose& start, const RobotPose& goal,
                           double start_time) {
  return planImpl(maps, start, nullptr, goal, start_time);
}

Plan FootstepPlanner::planFromFeet(const PredictionMapSet::ConstPtr& maps, const Footstep& left, const Footstep& right,
                                   const RobotPose& goal, double start_time) {
  if (!std::isfinite(left.x) || !std::isfinite(left.y) || !std::isfinite(left.yaw) || !std::isfinite(right.x) ||
      !std::isfinite(right.y) || !std::isfinite(right.yaw))
    throw Error("FootstepPlanner::planFromFeet: a start foot is not finite");
  const Footstep feet[2] = {left, right};
  const RobotPose mid{0.5f * (left.x + right.x), 0.5f * (left.y + right.y), left.yaw};
  return planImpl(maps, mid, feet, goal, start_time);
}

namespace {
// The support height near p: the median of the known planar cells within radius, else 0.
float supportHeight(const PredictionMapSet& maps, const Position& p, double t, float radius) {
  const GridGeometry& g = maps.geometry();
  std::vector<float> h;
  const int n = static_cast<int>(std::ceil(radius / g.resolution()));
  Index centre;
  if (!g.index(p, centre)) return 0.f;
  for (int dr = -n; dr <= n; ++dr)
    for (int dc = -n; dc <= n; ++dc) {
      const Index i(centre.row + dr, centre.col + dc);
      if (!g.contains(i) || (dr * dr + dc * dc) > n * n) continue;
      const Position q = g.cellCentre(i);
      const float z = maps.height(q, t);
      if (std::isfinite(z) && maps.cellClass(q, t) == CellClass::Planar) h.push_back(z);
    }
  if (h.empty()) return 0.f;
  std::nth_element(h.begin(), h.begin() + h.size() / 2, h.end());
  return h[h.size() / 2];
}
}  // namespace

namespace {
// "; the nearest goal whose feet fit: (x, y)" (same heading, within 1 m, on a 2-cell
// lattice), or that there is none: so that the user can pick a goal the map knows.
template <typename PlaceFeet, typename Fits>
std::string nearestGoalNote(const PredictionMapSet& maps, const RobotPose& goal, PlaceFeet placeFeet, Fits fits) {
  const float step = 2.f * maps.geometry().resolution(), radius = 1.f;
  const int n = static_cast<int>(radius / step);
  float best = std::numeric_limits<float>::infinity();
  RobotPose found{};
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const float d = step * std::hypot(static_cast<float>(i), static_cast<float>(j));
      if (d > radius || d >= best) continue;
      const RobotPose p{goal.x + i * step, goal.y + j * step, goal.yaw};
      Footstep l, r;
      placeFeet(p, l, r);
      Index unused;
      if (!maps.geometry().index(Position(l.x, l.y), unused) || !maps.geometry().index(Position(r.x, r.y), unused))
        continue;
      if (fits(l, r, nullptr)) best = d, found = p;
    }
  if (!std::isfinite(best)) return "; no goal within 1 m has both feet on known planar ground";
  char text[128];
  std::snprintf(text, sizeof text, "; the nearest goal whose feet fit: (%.2f, %.2f), %.2f m away", found.x, found.y,
                best);
  return text;
}
}  // namespace

Plan FootstepPlanner::planImpl(const PredictionMapSet::ConstPtr& maps_ptr, const RobotPose& start,
                               const Footstep* feet, const RobotPose& goal, double start_time) {
  const auto t_begin = std::chrono::steady_clock::now();
  if (!maps_ptr) throw Error("FootstepPlanner::plan: no prediction map set");
  const PredictionMapSet& maps = *maps_ptr;
  if (maps.mapCount() <= 0) throw Error("FootstepPlanner::plan: the prediction map set has no maps");
  const GridGeometry& g = maps.geometry();
  for (const auto& [name, pose] : {std::pair<const char*, RobotPose>{"start", start}, {"goal", goal}}) {
    Index unused;
    if (!std::isfinite(pose.yaw) || !g.index(Position(pose.x, pose.y), unused))
      throw Error(std::string("FootstepPlanner::plan: the ") + name + " (" + std::to_string(pose.x) + ", " +
                  std::to_string(pose.y) + ") is outside the map or not finite");
  }
  if (!std::isfinite(start_time)) detail::throwInvalid("FootstepPlanner::plan", "start_time", start_time, "must be finite");
  const float margin = std::min(params_.edge_margin, maps.inflationRadius());
  const bool predict = params_.mode == Mode::Prediction;
  const auto mapTime = [&](double t) { return predict ? t : maps.stamp(); };

  Plan plan;
  // The start feet, either side of the start pose.
  const auto placeFeet = [&](const RobotPose& r, Footstep& left, Footstep& right) {
    std::tie(left, right) = feetAt(r, params_.robot.stance_width, 0.f, start_time);
  };
  Footstep sl, sr, gl, gr;
  placeFeet(start, sl, sr);
  placeFeet(goal, gl, gr);
  if (feet) {  // the robot's own feet: given, not checked
    sl = feet[0], sr = feet[1];
    sl.foot = Foot::Left, sr.foot = Foot::Right;
    for (Footstep* f : {&sl, &sr}) {
      Index unused;
      if (!g.index(Position(f->x, f->y), unused))
        throw Error("FootstepPlanner::planFromFeet: a start foot (" + std::to_string(f->x) + ", " +
                    std::to_string(f->y) + ") is outside the map");
      f->time = start_time;
      if (!std::isfinite(f->z)) f->z = supportHeight(maps, Position(f->x, f->y), start_time, 0.4f);
    }
  }
  for (Footstep* f : {&sl, &sr}) {
    if (feet) break;  // given, not checked
    const auto r = checkFoothold(maps, footRect(*f, params_), mapTime(start_time), margin);
    if (!r.ok() && r.reason != FootholdResult::Reason::NearEdge) {
      plan.status = Plan::Status::StartNotFoothold;
      plan.reason = "the start is not a foothold (a foot is not on known planar ground; a robot's own feet: "
                    "plan from them with planFromFeet)";
      return plan;
    }
    f->z = std::isfinite(r.height) ? r.height : maps.height(Position(f->x, f->y), start_time);
  }
  using Reason = FootholdResult::Reason;
  const auto goalFits = [&](const Footstep& l, const Footstep& r, Reason* why) {
    for (const Footstep* f : {&l, &r}) {
      const auto res = checkFoothold(maps, footRect(*f, params_), maps.horizon(), 0.f);
      if (!res.ok()) {
        if (why) *why = res.reason;
        return false;
      }
    }
    return true;
  };
  Reason why = Reason::Ok;
  if (!goalFits(gl, gr, &why)) {
    plan.status = Plan::Status::GoalNotFoothold;
    plan.reason = why == Reason::Unknown ? "the goal's cells are unknown (neither seen nor in the global map)"
                                         : "the goal is not on a planar region (its feet do not fit on one planar segment)";
    plan.reason += nearestGoalNote(maps, goal, placeFeet, goalFits);
    return plan;
  }
  buildHeuristic(maps, goal);
  buildAreaCounts(maps);

  float reach = 0.f;  // the farthest a step moves the stance foot
  for (const Action& a : actions_) reach = std::max(reach, std::hypot(a.dx, params_.robot.stance_width + a.dy));
  const float slack = params_.goal_tolerance + 0.5f * params_.robot.stance_width;
  const auto h = [&](const Footstep& f) {
    Index i = Index::Zero();
    if (!g.index(Position(f.x, f.y), i)) return std::numeric_limits<float>::infinity();
    const float d = heuristic_[g.offset(i)];
    return std::isinf(d) ? d : std::max(0.f, d / kOctileExcess - slack) / reach;
  };
  // Steps beyond the horizon all see the last map; the cap (kept in the key's 11 bits, and
  // computed in double so that a start long before the maps cannot overflow it) merges them.
  const double steps_to_horizon = std::ceil((maps.horizon() - start_time) / params_.robot.step_duration) + 1.0;
  const int step_cap = predict ? static_cast<int>(std::clamp(steps_to_horizon, 0.0, 2047.0)) : 0;
  const auto key = [&](const Node& n) {
    // Position bins of kStateCell (coarser than the map: footholds 1-2 cm apart are the
    // same choice to the search, and the state space shrinks by the square).
    const auto bx = static_cast<std::uint64_t>(std::floor((n.stance.x - g.origin().x()) / kStateCell));
    const auto by = static_cast<std::uint64_t>(std::floor((n.stance.y - g.origin().y()) / kStateCell));
    const int yaw_bin = static_cast<int>(std::lround((wrapAngle(n.stance.yaw) + M_PI) / (2 * M_PI) * kYawBins)) % kYawBins;
    return (bx << 40) | (by << 20) | (static_cast<std::uint64_t>(yaw_bin) << 12) |
           (static_cast<std::uint64_t>(std::min(std::max(n.step, 0), step_cap)) << 1) |
           static_cast<std::uint64_t>(n.stance.foot);
  };
  const auto elapsed_ms = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_begin).count();
  };
  // One weighted A* search with f = g + w h. Returns Found (into best if cheaper),
  // Unreachable, or BudgetExhausted.
  const auto search = [&](float w, Plan& best) {
    std::vector<Node> nodes;
    nodes.reserve(1 << 15);
    using Item = std::pair<float, int>;  // f, node
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    std::unordered_set<std::uint64_t> closed;
    closed.reserve(1 << 14);
    for (const auto& [stance, other] : {std::pair<Footstep, Footstep>{sl, sr}, {sr, sl}}) {
      Node n;
      n.stance = stance;
      n.swing_from = other;
      nodes.push_back(n);
      open.push({w * h(stance), static_cast<int>(nodes.size()) - 1});
    }
    while (!open.empty()) {
      if (best.expansions >= params_.max_expansions || elapsed_ms() > params_.time_budget_ms)
        return Plan::Status::BudgetExhausted;
      const int id = open.top().second;
      open.pop();
      // With a plan in hand, nodes that cannot beat it are not worth expanding.
      if (best.found() && nodes[id].g + h(nodes[id].stance) >= best.cost) continue;
      if (!closed.insert(key(nodes[id])).second) continue;
      ++best.expansions;
      const Node cur = nodes[id];
      const Foot swing_side = cur.swing_from.foot;
      const float sign = swing_side == Foot::Left ? 1.f : -1.f;
      const double t_lift = start_time + cur.step * params_.robot.step_duration;
      const double t_land = t_lift + params_.robot.step_duration;
      const float cy = std::cos(cur.stance.yaw), sy = std::sin(cur.stance.yaw);
      for (const Action& a : actions_) {
        Node n;
        n.parent = id;
        n.step = cur.step + 1;
        n.g = cur.g + a.cost;
        n.swing_from = cur.stance;
        const float lx = a.dx, ly = sign * (params_.robot.stance_width + a.dy);
        n.stance = {swing_side, cur.stance.x + cy * lx - sy * ly, cur.stance.y + sy * lx + cy * ly, 0.f,
                    wrapAngle(cur.stance.yaw + sign * a.dyaw), t_land};
        const float hn = h(n.stance);
        if (std::isinf(hn) || closed.count(key(n))) continue;
        // Cheap rejection first: the centre cell alone fails most candidates.
        const auto centre = maps.at(Position(n.stance.x, n.stance.y), mapTime(t_land));
        if (centre.cls != CellClass::Planar || centre.dynamic || centre.edge_distance < margin) continue;
        // ... then the four corners (same segment, planar, off the edges), then the sole.
        bool corners_ok = true;
        const float ca = std::cos(n.stance.yaw), sa = std::sin(n.stance.yaw);
        for (const float u : {-0.5f, 0.5f})
          for (const float v : {-0.5f, 0.5f}) {
            if (!corners_ok) break;
            const float lu = u * params_.robot.foot_length - (u > 0 ? 1.f : -1.f) * 0.5f * g.resolution();
            const float lv = v * params_.robot.foot_width - (v > 0 ? 1.f : -1.f) * 0.5f * g.resolution();
            const auto k = maps.at(Position(n.stance.x + ca * lu - sa * lv, n.stance.y + sa * lu + ca * lv), mapTime(t_land));
            corners_ok = k.cls == CellClass::Planar && !k.dynamic && k.label == centre.label && k.edge_distance >= margin;
          }
        if (!corners_ok) continue;
        const auto r = checkFoothold(maps, footRect(n.stance, params_), mapTime(t_land), margin);
        if (!r.ok() || std::abs(r.height - cur.stance.z) > params_.robot.max_step_height) continue;
        n.stance.z = r.height;
        if (!standClear(maps, n.stance, t_land, t_land + params_.robot.step_duration)) continue;
        if (!swingClear(maps, cur.swing_from, n.stance, cur.stance.z, t_lift, t_land)) continue;
        nodes.push_back(n);
        const int nid = static_cast<int>(nodes.size()) - 1;
        const Eigen::Vector2f mid = 0.5f * Eigen::Vector2f(n.stance.x + cur.stance.x, n.stance.y + cur.stance.y);
        if ((mid - Eigen::Vector2f(goal.x, goal.y)).norm() <= params_.goal_tolerance &&
            std::abs(wrapAngle(n.stance.yaw - goal.yaw)) <= 0.5f) {
          if (!best.found() || n.g < best.cost) {
            std::vector<Footstep> rev;
            for (int i = nid; i >= 0; i = nodes[i].parent) {
              rev.push_back(nodes[i].stance);
              if (nodes[i].parent < 0) rev.push_back(nodes[i].swing_from);
            }
            best.footsteps.assign(rev.rbegin(), rev.rend());
            best.cost = n.g;
            best.status = Plan::Status::Found;
          }
          return Plan::Status::Found;
        }
        open.push({n.g + w * hn, nid});
      }
    }
    return Plan::Status::Unreachable;
  };
  // Anytime: a greedy search first (a plan fast), then lower weights down to
  // heuristic_weight while the budget lasts, keeping the cheapest plan.
  Plan::Status last = Plan::Status::Unreachable;
  for (float w = std::max(params_.initial_weight, params_.heuristic_weight);; w = std::max(params_.heuristic_weight, 0.5f * w)) {
    const bool had_plan = plan.found();
    last = search(w, plan);
    if (last == Plan::Status::Found) plan.final_weight = w;
    if (!had_plan && plan.found()) plan.first_plan_ms = elapsed_ms(), plan.first_plan_expansions = plan.expansions;
    if (last != Plan::Status::Found || w <= params_.heuristic_weight) break;
  }
  plan.planning_ms = elapsed_ms();
  if (plan.found()) return plan;
  plan.status = last;
  if (last == Plan::Status::BudgetExhausted)
    plan.reason = "no path within the budget (" + std::to_string(plan.expansions) + " expansions, " +
                  std::to_string(plan.planning_ms) + " ms)";
  else
    plan.reason = "the goal cannot be reached (" + std::to_string(plan.expansions) + " footholds explored)";
  return plan;
}

}  // namespace predmap
