#pragma once
/// \file replanning_planner.h
/// \brief ReplanningPlanner: closed-loop footstep planning. At each new snapshot the walk is
/// planned again from the step the robot will stand on next, keeping the steps it has
/// taken or is taking.
#include <predmap/planning/footstep_planner.h>
#include <predmap/planning/step_validator.h>

#include <limits>
#include <utility>
#include <vector>

namespace predmap {

/// Keeps a walk (the footsteps taken, committed and planned, in the order of their landing
/// times) and replans its future on each new PredictionMapSet.
///
/// A replan at time `now` keeps every step that has lifted by then (landed, or in the air:
/// step k swings during [time_k - step_duration, time_k]) and `committed_steps` more of the
/// current plan (time for planning and for the walking controller). The rest of the current
/// plan is checked step by step in the new maps with the planner's own StepValidator (each
/// step in the map of its time); if every step still holds, it is kept (warm: under a
/// millisecond, BM_Replan, instead of a search). Otherwise the rest is repaired with
/// FootstepPlanner::repairFromFeet from the two feet the kept steps leave, the first new step
/// lifting when the last kept one has landed (or now, when the robot stands): the search ends
/// as soon as it can step back onto the old rest where that holds again (a detour around
/// the step a new prediction blocks: BM_Replan on gap, 3.5 ms instead of 16 ms for a
/// whole new search), or at the goal. When no plan is found the walk ends after the kept
/// steps: the robot stops and stands, and a later replan may find a way again (a passing
/// object has cleared it). Once its searches have failed for walk_on_after seconds, a
/// search that reached a state at least a step nearer the goal (by its heuristic) where no
/// predicted object comes (Plan::partial) sends the walk there, and the next replan
/// searches again from nearer (Approaching): a goal whose approach the robot cannot see
/// from where it stands (in a post's shadow) is seen once it has walked on. A goal the
/// maps do not show as a foothold (a head camera sees it only as it comes nearer; it may
/// lie in a shadow) is approached: the walk heads for the nearest
/// pose within 1 m of it whose feet fit (Plan::nearest_goal), replanning to the goal itself
/// as soon as it fits; when the search toward that pose fails too, its Plan::partial is
/// the way that walking on takes. A goal beyond the maps' grid (a far goal; a grid that moves with
/// the robot, PipelineConfig::follow) is approached the same way, through a pose on the way to it
/// at most approach_distance ahead inside the grid. An old plan is not kept past a failed replan:
/// it was made on older maps and may now walk into a predicted object.
class ReplanningPlanner {
public:
  struct Parameters {
    FootstepPlanner::Parameters planner;
    /// Planned steps kept beyond those that have lifted, at every replan.
    int committed_steps = 0;
    /// How far ahead, m, the pose toward a goal beyond the grid is put (nearer if the grid
    /// ends sooner: it keeps 0.3 m inside): within the camera's good range.
    float approach_distance = 2.5f;
    /// How long, s, the robot stands while its searches fail before it walks on to the
    /// state nearest the goal that a search reached (Plan::partial); infinite: never. Short
    /// waits are for a way that a passing object blocks (at 0.5 m/s it clears a 1 m wide
    /// path in 2 s), where a detour would cost more than the wait.
    double walk_on_after = 2.0;
  };
  enum class Status {
    Kept,       ///< the current plan's rest holds in the new maps: it stays
    Replanned,  ///< a new plan to the goal from the kept steps (lastPlan().rejoined: a repair)
    AtGoal,     ///< the kept steps end at the goal: nothing to plan
    /// the goal does not fit in the maps (unseen, in a shadow) or lies beyond their grid,
    /// or the search failed: walking toward the nearest pose that fits
    /// (Plan::nearest_goal), toward the goal, or to the state nearest the goal that the
    /// search reached (Plan::partial), to look again from there
    Approaching,
    Stopped,  ///< no plan: the walk ends after the kept steps (see lastPlan().reason)
  };

  ReplanningPlanner() : ReplanningPlanner(Parameters()) {}
  /// Throws predmap::Error for parameters out of range (FootstepPlanner's, committed_steps
  /// < 0 or > 100, approach_distance outside [0.5, 100] m, walk_on_after negative or NaN).
  explicit ReplanningPlanner(const Parameters& p);

  /// Begins a walk to goal from the robot's feet at time t (taken as given, as in
  /// planFromFeet; a z that is not finite becomes the support height at the first replan).
  /// Throws predmap::Error for non-finite feet, goal or time.
  void start(const Footstep& left, const Footstep& right, const RobotPose& goal, double t);
  /// Replans on maps at time now (>= the previous replan's and the start's). Throws
  /// predmap::Error before start(), for a null set, or for now not finite or going back;
  /// FootstepPlanner's errors (the robot's feet outside the map, ...) pass through and leave
  /// the walk as it was.
  Status replan(const PredictionMapSet::ConstPtr& maps, double now);

  /// The walk: the two start feet, then every step in landing order.
  const std::vector<Footstep>& footsteps() const { return walk_; }
  /// The steps of walk() that have landed by time t.
  std::vector<Footstep> landedBy(double t) const;
  /// The last replan's plan (status, reason, expansions, time); its footsteps start at the
  /// kept feet.
  const Plan& lastPlan() const { return last_; }
  /// Whether the walk ends at the goal (the feet's midpoint within the goal tolerance).
  bool endsAtGoal() const;
  /// Whether the robot stands at the goal at time t: the walk ends there and has landed.
  bool arrived(double t) const { return endsAtGoal() && t >= walk_.back().time; }
  /// The two feet that stand (the latest landed of each side) at time t: the robot's
  /// support, from which its body and head pose follow.
  std::pair<Footstep, Footstep> feetAt(double t) const;

  long replans() const { return replans_; }  ///< replans that searched (not Kept, not AtGoal)
  long stops() const { return stops_; }      ///< replans that found no plan
  const Parameters& parameters() const { return params_; }

private:
  /// Throws predmap::Error for the bad input replan() names.
  void checkReplan(const PredictionMapSet::ConstPtr& maps, double now) const;
  std::size_t keptSteps(double now) const;
  /// Whether walk_'s steps from index first on all hold in maps; their heights updated.
  bool restHolds(const PredictionMapSet& maps, std::size_t first);
  /// replan() but for checking its input and the failed searches' clock.
  Status replanWalk(const PredictionMapSet::ConstPtr& maps, double now);
  /// Where a new walk starts: the feet the kept steps leave, and when its first step lifts.
  struct Start {
    Footstep left, right;
    double from = 0.0;
  };
  /// A goal that does not fit (plan): whether the walk now heads for plan.nearest_goal
  /// (see the .cpp).
  bool approachNearestGoal(const PredictionMapSet::ConstPtr& maps, Plan& plan,
                           std::vector<Footstep>& walk, const Start& start, bool keep_rest);
  /// After a failed search (last_): the walk (the kept steps) stops, or walks on.
  Status noPlan(std::vector<Footstep> walk, double now);
  /// Whether last_, a failed search, leaves a way nearer the goal to walk (see the .cpp);
  /// if so, last_.footsteps holds it.
  bool walkPartWay();
  /// walk_ = walk (the kept steps) and the new steps of last_.
  void adopt(std::vector<Footstep> walk);

  Parameters params_;
  FootstepPlanner planner_;
  StepValidator validator_;  // for restHolds(), its storage kept between replans
  RobotPose goal_;
  std::vector<Footstep> walk_;
  Plan last_;
  double last_time_ = 0.0;
  bool started_ = false;
  bool approaching_ = false;  // walk_ ends at a nearest goal, not at goal_
  double failing_since_ = std::numeric_limits<double>::quiet_NaN();  // searches fail since
  bool walking_on_ = false;  // this replan took a failed search's Plan::partial
  long replans_ = 0, stops_ = 0;
};

}  // namespace predmap
