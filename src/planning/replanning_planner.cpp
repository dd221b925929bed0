#include <predmap/common/error.h>
#include <predmap/planning/replanning_planner.h>

#include "footstep_search.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace predmap {

namespace {
bool finite(const Footstep& f) {
  return std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.yaw);
}

// The latest footstep of each side landed by t (the start feet, walk[0] left and walk[1]
// right, whatever t).
std::pair<Footstep, Footstep> latestFeet(const std::vector<Footstep>& walk, double t) {
  std::pair<Footstep, Footstep> feet{walk[0], walk[1]};
  for (std::size_t k = 2; k < walk.size() && walk[k].time <= t; ++k)
    (walk[k].foot == Foot::Left ? feet.first : feet.second) = walk[k];
  return feet;
}

// A pose on the way from `from` to the goal, at most `distance` ahead and 0.3 m inside the
// grid, facing the goal; false if even 0.3 m ahead is not inside.
bool poseToward(const GridGeometry& g, const Position& from, const RobotPose& goal, float distance,
                RobotPose& out) {
  constexpr float kInset = 0.3f, kStep = 0.05f;
  const Position lo = g.origin() + Position(kInset, kInset),
                 hi = g.origin() + g.length() - Position(kInset, kInset);
  const Position d = Position(goal.x, goal.y) - from;
  const float len = d.norm();
  if (!(len > 0.f)) return false;
  const Position dir = d / len;
  for (float s = std::min(len, distance); s >= kInset; s -= kStep) {
    const Position p = from + s * dir;
    if (p.x() >= lo.x() && p.y() >= lo.y() && p.x() <= hi.x() && p.y() <= hi.y()) {
      out = RobotPose{p.x(), p.y(), std::atan2(dir.y(), dir.x())};
      return true;
    }
  }
  return false;
}

bool insideGrid(const GridGeometry& g, const RobotPose& p) {
  Index unused;
  return g.index(Position(p.x, p.y), unused);
}

// Whether the walk's last feet stand at the goal, by the search's own goal test.
bool endsAt(const std::vector<Footstep>& walk, const RobotPose& goal, float tolerance) {
  const auto [l, r] = latestFeet(walk, walk.back().time);
  const Footstep& other = walk.back().foot == Foot::Left ? r : l;
  return feetAtGoal(walk.back(), other, goal, tolerance);
}
}  // namespace

ReplanningPlanner::ReplanningPlanner(const Parameters& p) : params_(p), planner_(p.planner) {
  if (p.committed_steps < 0 || p.committed_steps > 100)
    detail::throwInvalid("ReplanningPlanner", "committed_steps", p.committed_steps,
                         "must lie in [0, 100]");
  if (!(p.approach_distance >= 0.5f && p.approach_distance <= 100.f))
    detail::throwInvalid("ReplanningPlanner", "approach_distance", p.approach_distance,
                         "must lie in [0.5, 100] m");
  if (!(p.walk_on_after >= 0.0))  // +inf: never
    detail::throwInvalid("ReplanningPlanner", "walk_on_after", p.walk_on_after,
                         "must be >= 0 s (infinite: never walk on)");
}

void ReplanningPlanner::start(const Footstep& left, const Footstep& right, const RobotPose& goal,
                              double t) {
  if (!finite(left) || !finite(right))
    throw Error("ReplanningPlanner::start: a start foot is not finite");
  if (!std::isfinite(goal.x) || !std::isfinite(goal.y) || !std::isfinite(goal.yaw))
    throw Error("ReplanningPlanner::start: the goal is not finite");
  if (!std::isfinite(t)) detail::throwInvalid("ReplanningPlanner::start", "t", t, "must be finite");
  goal_ = goal;
  walk_ = {left, right};
  walk_[0].foot = Foot::Left, walk_[1].foot = Foot::Right;
  walk_[0].time = walk_[1].time = t;
  last_ = Plan();
  last_time_ = t;
  started_ = true;
  approaching_ = false;
  failing_since_ = std::numeric_limits<double>::quiet_NaN();
  replans_ = stops_ = 0;
}

// The start feet, the steps that have lifted by now, and committed_steps more.
std::size_t ReplanningPlanner::keptSteps(double now) const {
  const double lift = params_.planner.robot.step_duration;
  std::size_t n = 2;
  while (n < walk_.size() && walk_[n].time - lift <= now) ++n;
  return std::min(walk_.size(), n + static_cast<std::size_t>(params_.committed_steps));
}

void ReplanningPlanner::checkReplan(const PredictionMapSet::ConstPtr& maps, double now) const {
  if (!started_) throw Error("ReplanningPlanner::replan: no walk: call start() first");
  if (!maps) throw Error("ReplanningPlanner::replan: no prediction map set");
  if (!std::isfinite(now) || now < last_time_)
    throw Error("ReplanningPlanner::replan: time " + std::to_string(now) +
                " is not finite or before the previous replan's or the start's, " +
                std::to_string(last_time_));
}

ReplanningPlanner::Status ReplanningPlanner::replan(const PredictionMapSet::ConstPtr& maps,
                                                    double now) {
  checkReplan(maps, now);
  walking_on_ = false;
  const Status status = replanWalk(maps, now);
  // A plan (or a walk kept) ends the failed searches' wait; walking on does not.
  if (status != Status::Stopped && !walking_on_)
    failing_since_ = std::numeric_limits<double>::quiet_NaN();
  return status;
}

ReplanningPlanner::Status ReplanningPlanner::replanWalk(const PredictionMapSet::ConstPtr& maps,
                                                        double now) {
  std::vector<Footstep> walk(walk_.begin(),
                             walk_.begin() + static_cast<std::ptrdiff_t>(keptSteps(now)));
  const bool has_rest = walk_.size() > walk.size();
  if (endsAt(walk, goal_, params_.planner.goal_tolerance)) {
    last_time_ = now;
    walk_ = std::move(walk);
    approaching_ = false;
    return Status::AtGoal;
  }
  // The rest of a plan to the goal is kept if it holds, else repaired: the search may end
  // on it where it holds again.
  std::vector<Footstep> old_rest;
  if (has_rest && !approaching_ && endsAtGoal()) {
    if (restHolds(*maps, walk.size())) {
      last_time_ = now;
      return Status::Kept;
    }
    old_rest.assign(walk_.begin() + static_cast<std::ptrdiff_t>(walk.size()), walk_.end());
  }
  const auto [left, right] = latestFeet(walk, walk.back().time);
  // The first new step lifts when the last kept one has landed, or now if the robot stands.
  const double from = std::max(now, walk.back().time);
  // A goal beyond the maps' grid (far, or ahead of a grid that follows the robot): plan to
  // a pose on the way to it instead, approached as a goal the maps do not show yet.
  RobotPose target = goal_;
  bool beyond = false;
  if (!insideGrid(maps->geometry(), goal_)) {
    const Position mid(0.5f * (left.x + right.x), 0.5f * (left.y + right.y));
    beyond = poseToward(maps->geometry(), mid, goal_, params_.approach_distance, target);
  }
  if (beyond && has_rest && approaching_ && restHolds(*maps, walk.size())) {
    last_time_ = now;
    return Status::Approaching;
  }
  Plan plan = planner_.repairFromFeet(maps, left, right, target, from, old_rest);
  last_time_ = now;
  ++replans_;
  if (plan.status == Plan::Status::GoalNotFoothold && plan.has_nearest_goal &&
      approachNearestGoal(maps, plan, walk, {left, right, from},
                          !beyond && has_rest && approaching_))
    return Status::Approaching;
  last_ = std::move(plan);
  approaching_ = false;
  if (!last_.found()) return noPlan(std::move(walk), now);
  adopt(std::move(walk));
  approaching_ = beyond;
  return beyond ? Status::Approaching : Status::Replanned;
}

// The goal does not fit in what the maps know (unseen, in a shadow, under an object): the
// walk heads for the nearest pose that does, and looks again from there. True when that is
// the walk now: the approach kept (keep_rest: the rest is one, and it holds) or a new one
// to that pose (last_ holds its plan). False when the search toward it fails too: plan then
// carries what that search reached (Plan::partial), the way that walking on takes (the
// search to the goal itself ran no steps).
bool ReplanningPlanner::approachNearestGoal(const PredictionMapSet::ConstPtr& maps, Plan& plan,
                                            std::vector<Footstep>& walk, const Start& start,
                                            bool keep_rest) {
  if (keep_rest && restHolds(*maps, walk.size())) {
    last_ = std::move(plan);
    return true;
  }
  Plan toward = planner_.planFromFeet(maps, start.left, start.right, plan.nearest_goal, start.from);
  if (toward.found()) {
    last_ = std::move(toward);
    adopt(std::move(walk));
    approaching_ = true;
    return true;
  }
  plan.reason += "; toward it: " + toward.reason;
  plan.expansions += toward.expansions;
  plan.planning_ms += toward.planning_ms;
  plan.partial = std::move(toward.partial);
  plan.partial_gain = toward.partial_gain;
  return false;
}

// The search failed: the walk ends after the kept steps, or, once the searches have failed
// for walk_on_after, goes on to the nearest state that this one reached.
ReplanningPlanner::Status ReplanningPlanner::noPlan(std::vector<Footstep> walk, double now) {
  if (std::isnan(failing_since_)) failing_since_ = now;
  if (now - failing_since_ >= params_.walk_on_after && walkPartWay()) {
    adopt(std::move(walk));
    approaching_ = walking_on_ = true;
    return Status::Approaching;
  }
  ++stops_;
  walk_ = std::move(walk);
  return Status::Stopped;
}

// A search that fails far from the goal (its budget spent, or every state it can reach
// explored) has still found a way nearer: last_ takes its path to the state nearest the
// goal, so that the robot walks on and looks again, instead of standing where its view of
// the goal's surroundings never changes (a goal beside a post, its approach in the post's
// shadow). Only a way at least kMinGain steps nearer by the heuristic is taken: near the
// goal, a shuffle on the spot would show nothing new.
bool ReplanningPlanner::walkPartWay() {
  constexpr float kMinGain = 1.f;
  if (last_.partial.size() <= 2 || !(last_.partial_gain >= kMinGain)) return false;
  last_.footsteps = std::move(last_.partial);
  last_.partial.clear();
  char gain[32];
  std::snprintf(gain, sizeof gain, "%.1f", last_.partial_gain);
  last_.reason += "; walking on to the state nearest the goal that the search reached (" +
                  std::string(gain) + " steps nearer)";
  return true;
}

// walk (the kept steps) followed by last_'s new steps; the plan's first two entries are
// the kept feet, with their support heights found.
void ReplanningPlanner::adopt(std::vector<Footstep> walk) {
  for (std::size_t k = 0; k < 2 && k < last_.footsteps.size(); ++k)
    for (auto f = walk.rbegin(); f != walk.rend(); ++f)
      if (f->foot == last_.footsteps[k].foot) {
        if (!std::isfinite(f->z)) f->z = last_.footsteps[k].z;
        break;
      }
  walk.insert(walk.end(),
              last_.footsteps.begin() + std::min<std::ptrdiff_t>(2, last_.footsteps.size()),
              last_.footsteps.end());
  walk_ = std::move(walk);
}

bool ReplanningPlanner::restHolds(const PredictionMapSet& maps, std::size_t first) {
  const FootstepPlanner::Parameters& p = params_.planner;
  validator_.prepare(maps, p.robot, p.edge_margin, p.mode == FootstepPlanner::Mode::Prediction);
  const std::vector<Footstep> kept(walk_.begin(),
                                   walk_.begin() + static_cast<std::ptrdiff_t>(first));
  const auto [left, right] = latestFeet(kept, kept.back().time);
  std::vector<Footstep> rest;
  if (!validator_.walkHolds(left, right, walk_.data() + first, walk_.data() + walk_.size(), 0.0,
                            &rest, StepValidator::Lift::Standing))
    return false;
  std::copy(rest.begin(), rest.end(), walk_.begin() + static_cast<std::ptrdiff_t>(first));
  return true;
}

std::vector<Footstep> ReplanningPlanner::landedBy(double t) const {
  std::vector<Footstep> out(walk_.begin(),
                            walk_.begin() + std::min<std::ptrdiff_t>(2, walk_.size()));
  for (std::size_t k = 2; k < walk_.size() && walk_[k].time <= t; ++k) out.push_back(walk_[k]);
  return out;
}

bool ReplanningPlanner::endsAtGoal() const {
  return started_ && endsAt(walk_, goal_, params_.planner.goal_tolerance);
}

std::pair<Footstep, Footstep> ReplanningPlanner::feetAt(double t) const {
  if (!started_) throw Error("ReplanningPlanner::feetAt: no walk: call start() first");
  return latestFeet(walk_, t);
}

}  // namespace predmap
