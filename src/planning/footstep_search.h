#pragma once
// FootstepSearch: one weighted A* pass over footstep states (open and closed sets,
// expansion), the part of FootstepPlanner that knows nothing of maps: the successor test
// is the StepValidator's, the estimate the FootstepHeuristic's.
#include <predmap/planning/footstep_heuristic.h>
#include <predmap/planning/footstep_planner.h>
#include <predmap/planning/step_validator.h>

#include <chrono>
#include <cstdint>
#include <utility>
#include <vector>

namespace predmap {

/// The box the action set spans, in the stance foot's frame (dx forward, dy outward beyond
/// the stance width, dyaw toward the swing side): a placement inside it is a step the robot
/// can take (the set is a grid over that box; its corners are actions).
struct ActionBounds {
  float dx_min = 0.f, dx_max = 0.f, dy_min = 0.f, dy_max = 0.f, dyaw_min = 0.f, dyaw_max = 0.f;
  static ActionBounds of(const std::vector<FootstepPlanner::Action>& actions);
};

/// What every pass of the search shares: the start feet (z known), the goal, the parts,
/// the limits.
struct FootstepSearchProblem {
  Footstep left, right;
  RobotPose goal;
  double start_time = 0.0;
  const std::vector<FootstepPlanner::Action>* actions = nullptr;
  const FootstepHeuristic* heuristic = nullptr;
  const StepValidator* validator = nullptr;
  ActionBounds reach;  // of *actions
  // A repair's old steps, alternating feet (FootstepPlanner::repairFromFeet), or nullptr.
  const std::vector<Footstep>* rest = nullptr;
  GridGeometry grid;  // for the closed set's position bins
  float stance_width = 0.2f;
  double step_duration = 0.8;
  float goal_tolerance = 0.15f;
  int step_cap = 0;         // steps past it see the same map (0: the step is not part of the state)
  long max_expansions = 0;  // over all passes, counted in Plan::expansions
  double time_budget_ms = 0.0;  // over all passes, from started
  std::chrono::steady_clock::time_point started;
};

/// The search's goal test, also the replanner's: the feet's midpoint within tolerance of
/// the goal, and the latest foot (latest) turned within 0.5 rad of its heading.
bool feetAtGoal(const Footstep& latest, const Footstep& other, const RobotPose& goal,
                float tolerance);

class FootstepSearch {
public:
  using Problem = FootstepSearchProblem;

  explicit FootstepSearch(const Problem& p) : p_(p) {}

  /// One pass with f = g + w h: Found (the plan goes into best if it is cheaper),
  /// Unreachable, or BudgetExhausted. Nodes that cannot beat best's cost are not expanded.
  Plan::Status run(float w, Plan& best) const;

  double elapsedMs() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - p_.started)
        .count();
  }

private:
  struct Node {
    Footstep stance, swing_from;  // the foot standing, and where the other one will lift from
    int parent = -1;
    int step = 0;  // steps taken: the stance foot landed at start_time + step * duration
    float g = 0.f;
  };
  std::uint64_t key(const Node& n) const;
  bool atGoal(const Node& n, const Node& parent) const;
  /// The node that action a makes of node cur (index id; cy, sy: the cosine and sine of
  /// its stance yaw), its swing foot landing at t_land.
  Node successor(const Node& cur, int id, const FootstepPlanner::Action& a, float cy, float sy,
                 double t_land) const;
  /// Whether the swing foot of node id, landing at t_land, can land on a step of p_.rest
  /// from which the rest holds, shifted in time; if so, the plan through id and that rest
  /// goes into best.
  bool rejoin(const std::vector<Node>& nodes, int id, double t_land, Plan& best) const;
  bool withinReach(const Footstep& stance, const Footstep& landing) const;
  /// The StepValidator's test of the step from cur to n (n.stance.z set on true).
  bool accepts(const Node& cur, Node& n, double t_lift, double t_land) const;
  /// The footsteps from the start feet to node id.
  static std::vector<Footstep> path(const std::vector<Node>& nodes, int id);
  static void trace(const std::vector<Node>& nodes, int id, float cost, Plan& best);
  /// A pass that ends without a plan: into best.partial, the path to the state nearest the
  /// goal by the heuristic whose feet stay clear of predicted objects from then on, if it
  /// is nearer than the start feet (none if best holds a plan).
  void keepPartial(const std::vector<Node>& nodes, Plan& best) const;

  const Problem& p_;
};

}  // namespace predmap
