#pragma once
// The footstep-planning options that predmap_plan and the viewer share: the robot's start,
// the goal, the static baseline and the search's budget.
#include "cli.h"

#include <predmap/planning/footstep_planner.h>

namespace predmap_apps {

struct PlannerOptions {
  /// The feet's midpoint and heading; the robot's own feet, taken as given on camera input.
  predmap::RobotPose start{0.65f, 0.f, 0.f};
  predmap::RobotPose goal{3.65f, 0.f, 0.f};
  bool goal_given = false;  // --goal was on the command line
  predmap::FootstepPlanner::Parameters params;
};

/// The options' lines for --help.
extern const char* const kPlannerHelp;

/// Consumes option a (and its values) if it is one of the planner options; false if not.
/// Throws predmap::Error naming the option for a bad value.
bool parsePlannerOption(const std::string& a, ArgReader& args, PlannerOptions& o);

/// Throws predmap::Error "NAME (x, y) lies outside GRID_NAME (x ..., y ...)NOTE" unless pose
/// p lies in the grid.
void checkInGrid(const char* name, const predmap::RobotPose& p, const predmap::GridGeometry& grid,
                 const char* grid_name = "the grid", const char* note = "");

/// Throws predmap::Error naming what does not fit: with a --goal given, a start or goal
/// outside the grid (not checked for a grid that moves with the camera, grid_moves: it may
/// reach them later; the planner says so per plan meanwhile); a planner parameter out of range.
void checkPlannerOptions(const PlannerOptions& o, const predmap::GridGeometry& grid,
                         bool grid_moves = false);

}  // namespace predmap_apps
