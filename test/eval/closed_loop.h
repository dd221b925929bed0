#pragma once
// The closed loop in the simulator: the robot walks the 3 m task (planning_helpers.h's
// taskStart to taskGoal) while the world moves. Each frame the head camera, carried by the
// robot (the scenario's head pose, 0.65 m behind the start feet, moved with the feet's
// midpoint and heading), sees the scene; the Pipeline runs on what it sees; a
// ReplanningPlanner replans on the new maps from the step the robot will stand on next.
// The walk the robot took is then played against the simulator's truth.
#include <predmap/planning/replanning_planner.h>
#include <predmap/sim/execution.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "eval/camera_path.h"
#include "planning/planning_helpers.h"

namespace predmap_eval {

inline long kClosedLoopExpansions = 5000;  // predmap_eval_replanning --expansions

struct ClosedLoopSettings {
  InputPath path = InputPath::Camera;
  predmap::FootstepPlanner::Mode mode = predmap::FootstepPlanner::Mode::Prediction;
  double fps = 15.0;         // frames seen and replans, per second
  double observe = 1.0;      // s of standing and looking before the walk starts
  double time_limit = 30.0;  // s: a robot not at the goal by then has failed
  // The goal (default: the 3 m task's), and whether the grid follows the camera
  // (PipelineConfig::follow: needed for a goal beyond the scenario's grid).
  predmap::RobotPose goal = predmap_test::taskGoal();
  bool follow = false;
};

struct ClosedLoopResult {
  bool arrived = false;                     // at the goal within the time limit
  double arrival_time = NAN;                // s from the first frame
  predmap::sim::ExecutionResult execution;  // the walk taken, against the truth
  std::vector<predmap::Footstep> walk;      // the start feet and every step landed
  long frames = 0, searches = 0, kept = 0, stops = 0;
  long approaching = 0;           // replans that headed for the nearest pose to an unseen goal
  std::vector<double> replan_ms;  // every replan's wall time
  bool ok() const { return arrived && !execution.collided; }
};

// The planner the loop uses: one greedy pass bounded by expansions, since a plan is made
// again every frame. The budget is kept small (a tenth of the planner's default): a search
// that fails (a ball in the way for now) costs ~0.4 s instead of seconds, and the next
// frame tries again; the plans found in the 500-scene statistics take 60-75 expansions on
// average, the presets up to 1 300.
inline predmap::ReplanningPlanner::Parameters closedLoopPlanner(predmap::FootstepPlanner::Mode m) {
  predmap::ReplanningPlanner::Parameters p;
  p.planner.mode = m;
  p.planner.initial_weight = p.planner.heuristic_weight = 6.f;
  p.planner.max_expansions = kClosedLoopExpansions;
  return p;
}

// The head camera over the robot's feet: the scenario's head pose relative to the task's
// start, moved with the standing feet's midpoint and mean heading.
inline Eigen::Isometry3f headOver(const std::pair<predmap::Footstep, predmap::Footstep>& feet,
                                  const Eigen::Isometry3f& head_at_start) {
  const predmap::RobotPose s = predmap_test::taskStart();
  const Eigen::Isometry3f start_body =
      Eigen::Translation3f(s.x, s.y, 0.f) * Eigen::AngleAxisf(s.yaw, Eigen::Vector3f::UnitZ());
  const float yaw = std::atan2(std::sin(feet.first.yaw) + std::sin(feet.second.yaw),
                               std::cos(feet.first.yaw) + std::cos(feet.second.yaw));
  const Eigen::Isometry3f body = Eigen::Translation3f(0.5f * (feet.first.x + feet.second.x),
                                                      0.5f * (feet.first.y + feet.second.y), 0.f) *
                                 Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ());
  return body * start_body.inverse() * head_at_start;
}

inline ClosedLoopResult walkClosedLoop(const predmap::sim::Scenario& sc,
                                       const ClosedLoopSettings& s) {
  predmap::PipelineConfig config;
  config.follow.enabled = s.follow;
  ScenarioRun run(sc, s.path, 0.002f, config);
  predmap::ReplanningPlanner planner(closedLoopPlanner(s.mode));
  const auto feet = predmap::FootstepPlanner::feetAt(
      predmap_test::taskStart(), planner.parameters().planner.robot.stance_width, NAN, 0.0);
  planner.start(feet.first, feet.second, s.goal, 0.0);
  ClosedLoopResult r;
  double t = 0.0;
  for (long f = 0; (t = f / s.fps) <= s.time_limit + 1e-9; ++f) {
    run.setCameraPose(headOver(planner.feetAt(t), sc.camera_pose));
    const auto set = run.step(t, static_cast<std::uint32_t>(f + 1));
    ++r.frames;
    if (t + 1e-9 < s.observe) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const auto status = planner.replan(set, t);
    r.replan_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    r.kept += status == predmap::ReplanningPlanner::Status::Kept;
    r.approaching += status == predmap::ReplanningPlanner::Status::Approaching;
    if (std::getenv("PREDMAP_EVAL_TRACE"))  // each replan, for a look at one walk
      std::fprintf(stderr, "t %.2f: status %d, %.1f ms, %zu footsteps, %ld expansions; %s\n", t,
                   static_cast<int>(status), r.replan_ms.back(), planner.footsteps().size(),
                   planner.lastPlan().expansions, planner.lastPlan().reason.c_str());
    if (planner.arrived(t)) {
      r.arrived = true;
      r.arrival_time = t;
      break;
    }
  }
  r.searches = planner.replans();
  r.stops = planner.stops();
  r.walk = planner.landedBy(t);
  r.execution = predmap::sim::executePlan(sc.scene, r.walk, planner.parameters().planner.robot);
  return r;
}

}  // namespace predmap_eval
