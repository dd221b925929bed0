#pragma once
/// \file footstep_planner.h
/// \brief FootstepPlanner: time-aware A* over biped footsteps on a PredictionMapSet; each
/// step is checked in the map of the time the robot is expected to take it.
#include <predmap/common/robot_model.h>
#include <predmap/planning/foothold.h>
#include <predmap/planning/footstep.h>
#include <predmap/planning/footstep_heuristic.h>
#include <predmap/planning/step_validator.h>
#include <predmap/prediction/prediction_map_set.h>

#include <limits>
#include <memory>
#include <utility>
#include <vector>

namespace predmap {

struct FootstepSearchProblem;  // src/planning/footstep_search.h

/// Anytime weighted A* over footstep placements, in three parts: the search (open and
/// closed sets, expansion: src/planning/footstep_search.h), the StepValidator (each
/// step's foothold, stand and swing checks in the map of its time) and the
/// FootstepHeuristic (steps along a 2D shortest path to the goal).
///
/// State: the stance foot (side, position, yaw) and the step index; a step swings the
/// other foot to a placement relative to the stance foot from the action set. Step k lands
/// at start_time + k * step_duration and is checked in the map of that time (mode
/// Prediction) or in the current map (mode Static: the baseline that ignores prediction).
/// Closed set: (side, 4 cm position bin, yaw bin of 2 pi / 16, step index), the step index
/// capped at the first step past the horizon (after it every map is the last one); in
/// Static mode the step index is left out (every step sees the same map).
///
/// The budget is an expansion count, so that a plan is the same on every machine; a
/// wall-clock limit is available too (time_budget_ms).
class FootstepPlanner {
public:
  using Ptr = std::shared_ptr<FootstepPlanner>;
  enum class Mode { Prediction, Static };
  /// A relative placement of the swing foot in the stance foot's frame: forward dx,
  /// outward dy (away from the stance foot, added to the nominal stance width), turn dyaw
  /// (towards the swing side positive), and a cost (1 per step plus a penalty).
  struct Action {
    float dx, dy, dyaw, cost;
  };
  struct Parameters {
    RobotModel robot;  ///< feet, stance, step limits and duration (a REEM-C-sized humanoid)
    /// Distance of a foothold's cells from segment edges, m: a cell and a half, since a
    /// sole's cells are those whose centres it covers and an object's those whose centres
    /// its outline covers, so the sole and the object each reach up to half a cell beyond
    /// their cells (with 0.02, 6 of 460 top-view plans set a foot on a box's edge once the
    /// floor took the cells beside objects).
    float edge_margin = 0.03f;
    float goal_tolerance = 0.15f;  ///< the feet's midpoint within this of the goal, m
    /// The search's budget over all its passes (anytime: a plan found earlier is improved
    /// until it runs out): 60 000 expansions take 0.1-0.5 s on one core.
    long max_expansions = 60000;
    /// An optional wall-clock limit, ms (none by default: plans then do not depend on the
    /// machine's speed).
    double time_budget_ms = std::numeric_limits<double>::infinity();
    /// Anytime weighted A* (f = g + w h): a first search with w = initial_weight finds a
    /// plan fast; searches with w halved, down to heuristic_weight, improve it while the
    /// budget lasts (each plan costs at most w times the optimum; w = 1 is plain A*).
    float initial_weight = 6.f;
    float heuristic_weight = 1.5f;
    Mode mode = Mode::Prediction;
    /// Empty: the default set (forward up to max_step_length, back, sideways, turns).
    std::vector<Action> actions;
  };

  FootstepPlanner() { setParameters(Parameters()); }
  explicit FootstepPlanner(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range (a zero or negative budget, a
  /// non-positive foot size or step duration, ...).
  void setParameters(const Parameters& p);
  const Parameters& getParameters() const { return params_; }
  const std::vector<Action>& actions() const { return actions_; }

  /// Plans from start to goal, the first step lifting start_time (>= the set's t0) + one
  /// step duration later. Throws predmap::Error for a null set, a set with no maps, or a
  /// start or goal outside the map or not finite; a start or goal that is not a foothold
  /// is a Plan status with a reason.
  Plan plan(const PredictionMapSet::ConstPtr& maps, const RobotPose& start, const RobotPose& goal,
            double start_time);
  /// The same from the set's own time.
  Plan plan(const PredictionMapSet::ConstPtr& maps, const RobotPose& start, const RobotPose& goal) {
    return plan(maps, start, goal, maps ? maps->stamp() : 0.0);
  }

  /// Plans from the robot's current feet, taken as given: a head camera does not see its
  /// own feet, so the cells under them need not be known or planar (only inside the map).
  /// A foot's z, when not finite, is its support height: the median of the known planar
  /// cells within 0.4 m of it, or 0 (the levelled map frame's floor) when there are none.
  /// Same errors as plan() for the set, the goal and non-finite or outside feet.
  Plan planFromFeet(const PredictionMapSet::ConstPtr& maps, const Footstep& left,
                    const Footstep& right, const RobotPose& goal, double start_time);

  /// planFromFeet() that may end on the rest of an earlier plan to the same goal (a repair,
  /// for a plan blocked in one place by newer maps): the search also stops at the first
  /// state from which the swing foot can land on one of rest's steps (within the action
  /// set's reach of the stance foot) and every step of rest from there on, shifted in
  /// time by the same amount, holds in these maps. The plan then ends with those steps
  /// (their z and times updated). rest: steps in landing order, alternating feet, as
  /// Plan::footsteps after its start feet; empty: planFromFeet(). The search expands
  /// states in the same order as planFromFeet(), so it finds a plan whenever that does,
  /// with fewer expansions when the old plan is blocked early and rejoined soon.
  Plan repairFromFeet(const PredictionMapSet::ConstPtr& maps, const Footstep& left,
                      const Footstep& right, const RobotPose& goal, double start_time,
                      const std::vector<Footstep>& rest);

  /// The two feet of a robot pose: either side of its midpoint, stance_width apart, at
  /// height z and time t.
  static std::pair<Footstep, Footstep> feetAt(const RobotPose& pose, float stance_width,
                                              float z = 0.f, double time = 0.0);

  /// The default action set for the parameters.
  static std::vector<Action> defaultActions(const Parameters& p);

private:
  /// plan() and planFromFeet(): feet == nullptr places and checks the feet of start.
  /// rest: the old steps a repair may end on (nullptr: none).
  Plan planImpl(const PredictionMapSet::ConstPtr& maps, const RobotPose& start,
                const Footstep* feet, const RobotPose& goal, double start_time,
                const std::vector<Footstep>* rest = nullptr);
  void checkInputs(const PredictionMapSet::ConstPtr& maps, const RobotPose& start,
                   const RobotPose& goal, double start_time) const;
  bool startFeet(const PredictionMapSet& maps, const RobotPose& start, const Footstep* feet,
                 double start_time, Footstep& left, Footstep& right) const;
  bool goalFits(const PredictionMapSet& maps, const Footstep& l, const Footstep& r, double arrival,
                FootholdResult::Reason* why) const;
  /// Empty if the goal's feet fit from the earliest arrival on (see goalFits), else why
  /// not and the nearest goal that fits (also in plan.nearest_goal).
  std::string goalProblem(const PredictionMapSet& maps, const RobotPose& goal, double arrival,
                          Plan& plan) const;
  bool predictedAtGoal(const PredictionMapSet& maps, const Footstep& l, const Footstep& r) const;
  bool goalRegionFits(const PredictionMapSet& maps, const RobotPose& goal, double arrival) const;
  /// The earliest time the feet can stand at the goal: a lower bound (the feet's midpoint
  /// moves at most one reach per step), so that no reachable arrival is left out.
  double earliestArrival(const Footstep& left, const Footstep& right, const RobotPose& goal,
                         double start_time, float reach) const;
  void fillProblem(const PredictionMapSet& maps, const RobotPose& goal, double start_time,
                   FootstepSearchProblem& p) const;
  static void explainFailure(Plan::Status last, Plan& plan);

  Parameters params_;
  std::vector<Action> actions_;
  FootstepHeuristic heuristic_;  // rebuilt per plan, its storage kept
  StepValidator validator_;      // ditto
};

}  // namespace predmap
