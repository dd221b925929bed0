#include <predmap/common/error.h>
#include <predmap/planning/footstep_planner.h>

#include "footstep_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <tuple>
#include <vector>

namespace predmap {

namespace {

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
        float cost =
            1.f + 0.5f * std::abs(dyaw) + (dx < 0.f ? 0.3f : 0.f) + (dy > 0.f ? 0.05f : 0.f);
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
  if (!(p.time_budget_ms > 0.0))  // +inf: no wall-clock limit (the default)
    detail::throwInvalid(w, "time_budget_ms", p.time_budget_ms, "must be > 0 (infinite: no limit)");
  if (!(p.initial_weight >= 1.f) || !std::isfinite(p.initial_weight))
    detail::throwInvalid(w, "initial_weight", p.initial_weight, "must be finite and >= 1");
  if (!(p.heuristic_weight >= 1.f) || !std::isfinite(p.heuristic_weight))
    detail::throwInvalid(w, "heuristic_weight", p.heuristic_weight, "must be finite and >= 1");
  if (p.max_expansions <= 0)
    detail::throwInvalid(w, "max_expansions", p.max_expansions, "must be > 0");
  if (!(p.edge_margin >= 0.f) || !std::isfinite(p.edge_margin))
    detail::throwInvalid(w, "edge_margin", p.edge_margin, "must be finite and >= 0");
  for (const Action& a : p.actions)
    if (!std::isfinite(a.dx) || !std::isfinite(a.dy) || !std::isfinite(a.dyaw) || !(a.cost >= 1.f))
      throw Error(
          "FootstepPlanner: an action has a non-finite offset or a cost below 1 (the heuristic "
          "counts steps)");
  params_ = p;
  actions_ = p.actions.empty() ? defaultActions(p) : p.actions;
}

std::pair<Footstep, Footstep> FootstepPlanner::feetAt(const RobotPose& pose, float stance_width,
                                                      float z, double time) {
  const float lx = -std::sin(pose.yaw) * 0.5f * stance_width,
              ly = std::cos(pose.yaw) * 0.5f * stance_width;
  return {Footstep{Foot::Left, pose.x + lx, pose.y + ly, z, pose.yaw, time},
          Footstep{Foot::Right, pose.x - lx, pose.y - ly, z, pose.yaw, time}};
}

Plan FootstepPlanner::plan(const PredictionMapSet::ConstPtr& maps, const RobotPose& start,
                           const RobotPose& goal, double start_time) {
  return planImpl(maps, start, nullptr, goal, start_time);
}

Plan FootstepPlanner::planFromFeet(const PredictionMapSet::ConstPtr& maps, const Footstep& left,
                                   const Footstep& right, const RobotPose& goal,
                                   double start_time) {
  return repairFromFeet(maps, left, right, goal, start_time, {});
}

Plan FootstepPlanner::repairFromFeet(const PredictionMapSet::ConstPtr& maps, const Footstep& left,
                                     const Footstep& right, const RobotPose& goal,
                                     double start_time, const std::vector<Footstep>& rest) {
  if (!std::isfinite(left.x) || !std::isfinite(left.y) || !std::isfinite(left.yaw) ||
      !std::isfinite(right.x) || !std::isfinite(right.y) || !std::isfinite(right.yaw))
    throw Error("FootstepPlanner::planFromFeet: a start foot is not finite");
  for (const Footstep& f : rest)
    if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.yaw) ||
        !std::isfinite(f.time))
      throw Error("FootstepPlanner::repairFromFeet: a step of the rest is not finite");
  // A rest whose feet do not alternate is not a plan's: it is never rejoined.
  bool alternates = !rest.empty();
  for (std::size_t k = 1; k < rest.size(); ++k) alternates &= rest[k].foot != rest[k - 1].foot;
  const Footstep feet[2] = {left, right};
  const RobotPose mid{0.5f * (left.x + right.x), 0.5f * (left.y + right.y), left.yaw};
  return planImpl(maps, mid, feet, goal, start_time, alternates ? &rest : nullptr);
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
// The pose nearest to goal whose feet lie in the grid and fit: on a 2-cell lattice, at a
// distance in (beyond, radius], at the headings goal.yaw + dyaws; nearest first (ties in
// lattice order, then dyaws' order), so that the scan stops at the first fit. The goal pose
// itself is the caller's (it was checked first).
template <typename Fits>
bool nearestFit(const PredictionMapSet& maps, const RobotPose& goal, float beyond, float radius,
                std::initializer_list<float> dyaws, float stance_width, Fits fits, RobotPose& found,
                float& distance) {
  const float step = 2.f * maps.geometry().resolution();
  const int n = static_cast<int>(radius / step);
  struct Offset {
    float d;
    int i, j;
  };
  std::vector<Offset> offsets;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const float d = step * std::hypot(static_cast<float>(i), static_cast<float>(j));
      if (d > beyond && d <= radius) offsets.push_back({d, i, j});
    }
  std::stable_sort(offsets.begin(), offsets.end(),
                   [](const Offset& a, const Offset& b) { return a.d < b.d; });
  for (const Offset& o : offsets)
    for (const float dyaw : dyaws) {
      if (o.d == 0.f && dyaw == 0.f) continue;
      const RobotPose p{goal.x + o.i * step, goal.y + o.j * step, goal.yaw + dyaw};
      Footstep l, r;
      std::tie(l, r) = FootstepPlanner::feetAt(p, stance_width);
      Index unused;
      if (maps.geometry().index(Position(l.x, l.y), unused) &&
          maps.geometry().index(Position(r.x, r.y), unused) && fits(l, r)) {
        found = p, distance = o.d;
        return true;
      }
    }
  return false;
}
}  // namespace

void FootstepPlanner::checkInputs(const PredictionMapSet::ConstPtr& maps, const RobotPose& start,
                                  const RobotPose& goal, double start_time) const {
  if (!maps) throw Error("FootstepPlanner::plan: no prediction map set");
  if (maps->mapCount() <= 0)
    throw Error("FootstepPlanner::plan: the prediction map set has no maps");
  for (const auto& [name, pose] :
       {std::pair<const char*, RobotPose>{"start", start}, {"goal", goal}}) {
    Index unused;
    if (!std::isfinite(pose.yaw) || !maps->geometry().index(Position(pose.x, pose.y), unused))
      throw Error(std::string("FootstepPlanner::plan: the ") + name + " (" +
                  std::to_string(pose.x) + ", " + std::to_string(pose.y) +
                  ") is outside the map or not finite");
  }
  if (!std::isfinite(start_time))
    detail::throwInvalid("FootstepPlanner::plan", "start_time", start_time, "must be finite");
}

// The start feet with their heights: the robot's own (given, not checked; an unknown z is
// the support height around it), or those of the start pose, which must be footholds.
bool FootstepPlanner::startFeet(const PredictionMapSet& maps, const RobotPose& start,
                                const Footstep* feet, double start_time, Footstep& left,
                                Footstep& right) const {
  std::tie(left, right) = feetAt(start, params_.robot.stance_width, 0.f, start_time);
  if (feet) {
    left = feet[0], right = feet[1];
    left.foot = Foot::Left, right.foot = Foot::Right;
    for (Footstep* f : {&left, &right}) {
      Index unused;
      if (!maps.geometry().index(Position(f->x, f->y), unused))
        throw Error("FootstepPlanner::planFromFeet: a start foot (" + std::to_string(f->x) + ", " +
                    std::to_string(f->y) + ") is outside the map");
      f->time = start_time;
      if (!std::isfinite(f->z)) f->z = supportHeight(maps, Position(f->x, f->y), start_time, 0.4f);
    }
    return true;
  }
  const float margin = std::min(params_.edge_margin, maps.inflationRadius());
  const double t = params_.mode == Mode::Prediction ? start_time : maps.stamp();
  for (Footstep* f : {&left, &right}) {
    const auto r = checkFoothold(maps, footRect(*f, params_), t, margin);
    if (!r.ok() && r.reason != FootholdResult::Reason::NearEdge) return false;
    f->z = std::isfinite(r.height) ? r.height : maps.height(Position(f->x, f->y), start_time);
  }
  return true;
}

// Whether both goal feet fit in one map from the earliest arrival to the horizon (why not
// in the last map, when they do not). A goal that an object passes, or where one comes to
// rest after the robot can be there, is not refused: the search checks every step, the
// goal's included, in the map of its time, and what comes after the arrival is the
// replanner's (the horizon alone refused goals near where a ball may stop, though the
// robot is there and gone long before). The static planner knows only the current map's
// objects and keeps the horizon check it always had, so that its figures stay comparable.
bool FootstepPlanner::goalFits(const PredictionMapSet& maps, const Footstep& l, const Footstep& r,
                               double arrival, FootholdResult::Reason* why) const {
  const int last = maps.mapCount() - 1;
  const int from = params_.mode == Mode::Prediction ? maps.mapIndex(arrival).index : last;
  for (int k = last; k >= from; --k) {  // the last map first: the usual verdict, and the why
    bool fits = true;
    for (const Footstep* f : {&l, &r}) {
      const auto res = checkFoothold(maps, footRect(*f, params_), maps.mapTime(k), 0.f);
      if (!res.ok()) {
        if (why && k == last) *why = res.reason;
        fits = false;
        break;
      }
    }
    if (fits) return true;
  }
  return false;
}

std::string FootstepPlanner::goalProblem(const PredictionMapSet& maps, const RobotPose& goal,
                                         double arrival, Plan& plan) const {
  Footstep l, r;
  std::tie(l, r) = feetAt(goal, params_.robot.stance_width);
  FootholdResult::Reason why = FootholdResult::Reason::Ok;
  if (goalFits(maps, l, r, arrival, &why) || goalRegionFits(maps, goal, arrival)) return {};
  std::string reason =
      why == FootholdResult::Reason::Unknown
          ? "the goal's cells are unknown (neither seen nor in the global map)"
          : "the goal is not on a planar region (its feet do not fit on one planar segment)";
  if (why != FootholdResult::Reason::Unknown && predictedAtGoal(maps, l, r))
    reason +=
        " while a predicted object is there (a moving or stopping object's footprint, "
        "or its early-stop entry: early_stop_sigmas)";
  // "; the nearest goal whose feet fit" (same heading, within 1 m), so that the user can
  // pick a goal the map knows. Those within the tolerance were tried by goalRegionFits.
  const auto fits = [&](const Footstep& pl, const Footstep& pr) {
    return goalFits(maps, pl, pr, arrival, nullptr);
  };
  RobotPose found{};
  float d = 0.f;
  if (!nearestFit(maps, goal, params_.goal_tolerance, 1.f, {0.f}, params_.robot.stance_width, fits,
                  found, d))
    return reason + "; no goal within 1 m has both feet on known planar ground";
  plan.has_nearest_goal = true;
  plan.nearest_goal = found;
  char text[128];
  std::snprintf(text, sizeof text, "; the nearest goal whose feet fit: (%.2f, %.2f), %.2f m away",
                found.x, found.y, d);
  return reason + text;
}

// The search ends at any stance whose midpoint is within goal_tolerance of the goal and
// whose heading is within 0.5 rad of it: a goal whose exact feet are blocked (a ball
// resting over one of them) is still reachable if such a stance fits. Sampled on a 2-cell
// lattice at three headings; only refused goals get here.
bool FootstepPlanner::goalRegionFits(const PredictionMapSet& maps, const RobotPose& goal,
                                     double arrival) const {
  RobotPose found{};
  float d = 0.f;
  return nearestFit(
      maps, goal, -1.f, params_.goal_tolerance, {0.f, -0.4f, 0.4f}, params_.robot.stance_width,
      [&](const Footstep& l, const Footstep& r) { return goalFits(maps, l, r, arrival, nullptr); },
      found, d);
}

// Whether a placement of the last map lies over the goal's feet (the templates' windows:
// a cell or two of slack).
bool FootstepPlanner::predictedAtGoal(const PredictionMapSet& maps, const Footstep& l,
                                      const Footstep& r) const {
  Position lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const Footstep* f : {&l, &r})
    for (const Position& c : footRect(*f, params_).corners())
      lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  Index ilo, ihi;
  if (!maps.geometry().index(lo, ilo) || !maps.geometry().index(hi, ihi)) return false;
  return maps.placementsTouch(ilo, ihi, maps.mapCount() - 1);
}

double FootstepPlanner::earliestArrival(const Footstep& left, const Footstep& right,
                                        const RobotPose& goal, double start_time,
                                        float reach) const {
  // A step swings a foot from at most one reach behind the stance foot to at most one
  // ahead: the midpoint moves at most one reach.
  const float d =
      std::hypot(0.5f * (left.x + right.x) - goal.x, 0.5f * (left.y + right.y) - goal.y);
  const float steps = std::max(0.f, d - params_.goal_tolerance) / std::max(reach, 1e-3f);
  return start_time + std::floor(steps) * params_.robot.step_duration;
}

Plan FootstepPlanner::planImpl(const PredictionMapSet::ConstPtr& maps_ptr, const RobotPose& start,
                               const Footstep* feet, const RobotPose& goal, double start_time,
                               const std::vector<Footstep>* rest) {
  FootstepSearch::Problem problem;
  problem.started = std::chrono::steady_clock::now();
  checkInputs(maps_ptr, start, goal, start_time);
  const PredictionMapSet& maps = *maps_ptr;
  const bool predict = params_.mode == Mode::Prediction;
  Plan plan;
  if (!startFeet(maps, start, feet, start_time, problem.left, problem.right)) {
    plan.status = Plan::Status::StartNotFoothold;
    plan.reason =
        "the start is not a foothold (a foot is not on known planar ground; a robot's own feet: "
        "plan from them with planFromFeet)";
    return plan;
  }
  float reach = 0.f;  // the farthest a step moves the stance foot
  for (const Action& a : actions_)
    reach = std::max(reach, std::hypot(a.dx, params_.robot.stance_width + a.dy));
  const double arrival = earliestArrival(problem.left, problem.right, goal, start_time, reach);
  if (std::string why = goalProblem(maps, goal, arrival, plan); !why.empty()) {
    plan.status = Plan::Status::GoalNotFoothold;
    plan.reason = std::move(why);
    return plan;
  }
  heuristic_.build(maps, goal, params_.robot.max_step_height, predict, reach,
                   params_.goal_tolerance + 0.5f * params_.robot.stance_width);
  validator_.prepare(maps, params_.robot, params_.edge_margin, predict);
  fillProblem(maps, goal, start_time, problem);
  problem.rest = rest;
  const FootstepSearch search(problem);
  // Anytime: a greedy pass first (a plan fast), then lower weights down to heuristic_weight
  // while the budget lasts, keeping the cheapest plan.
  Plan::Status last = Plan::Status::Unreachable;
  for (float w = std::max(params_.initial_weight, params_.heuristic_weight);;
       w = std::max(params_.heuristic_weight, 0.5f * w)) {
    const bool had_plan = plan.found();
    last = search.run(w, plan);
    if (last == Plan::Status::Found) plan.final_weight = w;
    if (!had_plan && plan.found())
      plan.first_plan_ms = search.elapsedMs(), plan.first_plan_expansions = plan.expansions;
    if (last != Plan::Status::Found || w <= params_.heuristic_weight) break;
  }
  plan.planning_ms = search.elapsedMs();
  if (!plan.found()) explainFailure(last, plan);
  return plan;
}

void FootstepPlanner::fillProblem(const PredictionMapSet& maps, const RobotPose& goal,
                                  double start_time, FootstepSearchProblem& p) const {
  p.goal = goal;
  p.start_time = start_time;
  p.actions = &actions_;
  p.reach = ActionBounds::of(actions_);
  p.heuristic = &heuristic_;
  p.validator = &validator_;
  p.grid = maps.geometry();
  p.stance_width = params_.robot.stance_width;
  p.step_duration = params_.robot.step_duration;
  p.goal_tolerance = params_.goal_tolerance;
  // Steps beyond the horizon all see the last map; the cap (kept in the key's 11 bits, and
  // computed in double so that a start long before the maps cannot overflow it) merges them.
  const double steps_to_horizon =
      std::ceil((maps.horizon() - start_time) / params_.robot.step_duration) + 1.0;
  p.step_cap = params_.mode == Mode::Prediction
                   ? static_cast<int>(std::clamp(steps_to_horizon, 0.0, 2047.0))
                   : 0;
  p.max_expansions = params_.max_expansions;
  p.time_budget_ms = params_.time_budget_ms;
}

void FootstepPlanner::explainFailure(Plan::Status last, Plan& plan) {
  plan.status = last;
  if (last == Plan::Status::BudgetExhausted)
    plan.reason = "no path within the budget (" + std::to_string(plan.expansions) +
                  " expansions, " + std::to_string(plan.planning_ms) + " ms)";
  else
    plan.reason =
        "the goal cannot be reached (" + std::to_string(plan.expansions) + " footholds explored)";
}

}  // namespace predmap
