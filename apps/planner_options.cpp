#include "planner_options.h"

#include <cstdio>
#include <string>

namespace predmap_apps {

const char* const kPlannerHelp =
    "Planning:\n"
    "  --start x y yaw    the robot's feet: their midpoint and heading (default 0.65 0 0), on\n"
    "                     camera input taken as given (a head camera does not see them)\n"
    "  --goal x y yaw     the goal pose (default 3.65 0 0)\n"
    "  --goal-tolerance M the feet's midpoint ends within M of the goal (default 0.15)\n"
    "  --edge-margin M    a foothold's cells keep M from segment edges (default 0.03)\n"
    "  --static           ignore prediction: check every step in the current map\n"
    "  --expansions N     the search's budget, the same on every machine (default 60000)\n"
    "  --budget MS        also a planning time limit (default none)\n";

bool parsePlannerOption(const std::string& a, ArgReader& args, PlannerOptions& o) {
  constexpr double kFar = 1e6;  // metres or radians: finite, beyond any real map
  if (a == "--budget") {
    o.params.time_budget_ms = args.number(a, 1, 600000);
  } else if (a == "--expansions") {
    o.params.max_expansions = static_cast<long>(args.integer(a, 1, 100000000));
  } else if (a == "--goal-tolerance") {
    o.params.goal_tolerance = static_cast<float>(args.number(a, 0.0, 10.0));
  } else if (a == "--edge-margin") {
    o.params.edge_margin = static_cast<float>(args.number(a, 0.0, 1.0));
  } else if (a == "--static") {
    o.params.mode = predmap::FootstepPlanner::Mode::Static;
  } else if (a == "--start" || a == "--goal") {
    const auto v = args.numbers(a, 3, -kFar, kFar);
    predmap::RobotPose& p = a == "--start" ? o.start : o.goal;
    p.x = static_cast<float>(v[0]), p.y = static_cast<float>(v[1]),
    p.yaw = static_cast<float>(v[2]);
    if (a == "--goal") o.goal_given = true;
  } else {
    return false;
  }
  return true;
}

void checkInGrid(const char* name, const predmap::RobotPose& p, const predmap::GridGeometry& grid,
                 const char* grid_name, const char* note) {
  const predmap::Position& lo = grid.origin();
  const predmap::Position hi = lo + grid.length();
  if (p.x >= lo.x() && p.x <= hi.x() && p.y >= lo.y() && p.y <= hi.y()) return;
  char text[300];
  std::snprintf(text, sizeof text, "%s (%g, %g) lies outside %s (x %g..%g, y %g..%g)%s", name, p.x,
                p.y, grid_name, lo.x(), hi.x(), lo.y(), hi.y(), note);
  throw predmap::Error(text);
}

void checkPlannerOptions(const PlannerOptions& o, const predmap::GridGeometry& grid,
                         bool grid_moves) {
  if (o.goal_given && !grid_moves) {
    checkInGrid("--start", o.start, grid);
    checkInGrid("--goal", o.goal, grid);
  }
  predmap::FootstepPlanner check(o.params);  // validates the budget
}

}  // namespace predmap_apps
