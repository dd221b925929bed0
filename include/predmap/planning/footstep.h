#pragma once
/// \file footstep.h
/// \brief Footsteps, plans and the robot's foot and stepping limits.
#include <predmap/grid/types.h>

#include <string>
#include <vector>

namespace predmap {

enum class Foot : std::uint8_t { Left = 0, Right = 1 };

/// One placed foot: which, where (its rectangle's centre, height and yaw) and when it lands.
struct Footstep {
  Foot foot = Foot::Left;
  float x = 0.f, y = 0.f, z = 0.f, yaw = 0.f;
  double time = 0.0;
};

/// A robot pose for start and goal: the midpoint between the feet and the heading.
struct RobotPose {
  float x = 0.f, y = 0.f, yaw = 0.f;
};

/// The result of a search.
struct Plan {
  enum class Status { Found, StartNotFoothold, GoalNotFoothold, Unreachable, BudgetExhausted };
  Status status = Status::Unreachable;
  bool found() const { return status == Status::Found; }
  std::string reason;  ///< a sentence for the user when not found
  /// With status GoalNotFoothold: the nearest goal (the same heading, within 1 m) whose feet
  /// fit in the maps, when there is one (the reason names it too); a closed loop can walk
  /// there and look again.
  bool has_nearest_goal = false;
  RobotPose nearest_goal;
  std::vector<Footstep> footsteps;  ///< the two start feet first, then one per step
  /// With status BudgetExhausted or Unreachable: the footsteps (the two start feet first)
  /// to the state the search reached nearest the goal by its heuristic among those whose
  /// two feet no predicted object reaches from then on, and how many steps nearer than the
  /// start feet the heuristic puts it; empty when no such state is nearer. A closed loop
  /// can walk there and look again (ReplanningPlanner::Parameters::walk_on_after).
  /// ReplanningPlanner::lastPlan() with status GoalNotFoothold carries here the partial
  /// way of its search toward Plan::nearest_goal, when that one failed too.
  std::vector<Footstep> partial;
  float partial_gain = 0.f;
  double cost = 0.0;  ///< steps plus the penalties of the action set
  long expansions = 0;
  double planning_ms = 0.0;
  /// The anytime search's first plan (the greedy pass): when it was found, and how many
  /// expansions it took; the rest of the budget improved on it.
  double first_plan_ms = 0.0;
  long first_plan_expansions = 0;
  float final_weight = 0.f;  ///< the lowest heuristic weight whose search completed
  /// A repair (FootstepPlanner::repairFromFeet) that ended on the old plan's rest: the
  /// footsteps after rejoined_from are the old ones, shifted in time.
  bool rejoined = false;
  std::size_t rejoined_from = 0;
};

}  // namespace predmap
