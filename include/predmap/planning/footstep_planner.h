#pragma once
/// \file footstep_planner.h
/// \brief FootstepPlanner: time-aware A* over biped footsteps on a PredictionMapSet; each
/// step is checked in the map of the time the robot is expected to take it.
#include <predmap/common/robot_model.h>
#include <predmap/planning/foothold.h>
#include <predmap/planning/footstep.h>
#include <predmap/prediction/prediction_map_set.h>

#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace predmap {

/// Anytime weighted A* over footstep placements.
///
/// State: the stance foot (side, position, yaw) and the step index; a step swings the
/// other foot to a placement relative to the stance foot from the action set. Step k lands
/// at start_time + k * step_duration and is checked in the map of that time (mode
/// Prediction) or in the current map (mode Static: the baseline that ignores prediction):
/// - foothold: the whole foot rectangle on one planar segment, edge_margin from its edges,
///   not covered by a dynamic object (checkFoothold in foothold.h), within
///   max_step_height of the stance foot's height, so the robot can step onto flat objects;
///   and no predicted dynamic object reaches its cells while it stands (until the other foot
///   has swung: the occupancy bits of the maps bracketing that interval);
/// - swing: along the straight line from the foot's previous placement, every cell under
///   the sole (grown by edge_margin, as the map knows outlines only to a cell) is at most max_step_height above the higher
///   placement (it can step over low obstacles), and no predicted dynamic object covers it
///   in the maps bracketing the swing.
/// Heuristic: a 2D shortest-path distance from the goal (Dial's algorithm on a 5-7
/// chamfer metric) over the cells a foot can stand on or pass over, in metres divided by
/// the longest reach of a step and by the metric's worst excess over the Euclidean
/// distance; cells that cannot reach the goal are pruned at once. Walls: the rims of
/// obstacles taller than max_step_height, and the dynamic objects of the current map
/// (Static mode) or of the last map (Prediction mode: objects predicted to come to rest).
/// The search is weighted anyway, so the latter trades admissibility for guidance.
/// Closed set: (side, cell, yaw bin, step index), the step index capped at the first step
/// past the horizon (after it every map is the last one); in Static mode the step index is
/// left out (every step sees the same map).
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
    float edge_margin = 0.02f;      ///< distance of a foothold from segment edges, m
    float goal_tolerance = 0.15f;   ///< the feet's midpoint within this of the goal, m
    double time_budget_ms = 1000.0;  ///< search time limit (anytime: a plan found earlier is improved until it)
    /// Anytime weighted A* (f = g + w h): a first search with w = initial_weight finds a
    /// plan fast; searches with w halved, down to heuristic_weight, improve it while the
    /// budget lasts (each plan costs at most w times the optimum; w = 1 is plain A*).
    float initial_weight = 6.f;
    float heuristic_weight = 1.5f;
    long max_expansions = 200000;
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
  Plan planFromFeet(const PredictionMapSet::ConstPtr& maps, const Footstep& left, const Footstep& right,
                    const RobotPose& goal, double start_time);

  /// The two feet of a robot pose: either side of its midpoint, stance_width apart, at
  /// height z and time t.
  static std::pair<Footstep, Footstep> feetAt(const RobotPose& pose, float stance_width, float z = 0.f,
                                              double time = 0.0);

  /// The default action set for the parameters.
  static std::vector<Action> defaultActions(const Parameters& p);

private:
  struct Node;
  /// plan() and planFromFeet(): feet == nullptr places and checks the feet of start.
  Plan planImpl(const PredictionMapSet::ConstPtr& maps, const RobotPose& start, const Footstep* feet,
                const RobotPose& goal, double start_time);
  void buildHeuristic(const PredictionMapSet& maps, const RobotPose& goal);
  bool swingClear(const PredictionMapSet& maps, const Footstep& from, const Footstep& to, float stance_z,
                  double t_lift, double t_land) const;
  bool standClear(const PredictionMapSet& maps, const Footstep& foot, double t_land, double t_lift) const;

  Parameters params_;
  std::vector<Action> actions_;
  // Summed-area tables over the map, (rows + 1) x (cols + 1), for O(1) "is there anything
  // in this box" tests that let most swing and stance checks skip their sampling.
  struct AreaCount {
    std::vector<int> sum;
    int cols = 0;
    void build(const GridGeometry& g, const std::function<bool(std::size_t)>& flag);
    int count(int r0, int c0, int r1, int c1) const;  // inclusive, clipped by the caller
  };
  void buildAreaCounts(const PredictionMapSet& maps);
  bool boxHas(const AreaCount& a, const GridGeometry& g, Eigen::Vector2f lo, Eigen::Vector2f hi) const;
  std::vector<float> heuristic_;  // metres to the goal per cell (inf: cannot reach it)
  AreaCount tall_;      // cells higher than the lowest one plus max_step_height
  AreaCount occupied_;  // cells a predicted object covers in some map (Static: in the current one)
};

}  // namespace predmap
