#pragma once
// PlanWorker: the viewer's planner thread. It plans from the robot's feet to the goal on the
// newest prediction maps it was given, so that a plan is as fresh as the maps without
// slowing the pipeline's thread: a set posted while a plan runs replaces any set still
// waiting (the planner always works on the newest), and a new goal replans the newest set.
#include "planner_options.h"

#include <predmap/planning/footstep_planner.h>
#include <predmap/prediction/prediction_map_set.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace predmap_apps {

class PlanWorker {
public:
  /// One plan: for which frame's maps (and the maps themselves), to which goal; error is
  /// set instead when the planner refused its input (a goal outside the map, ...). A goal
  /// that is not a foothold (under a predicted object, not planar, unknown) is planned
  /// toward the nearest goal that fits, as ReplanningPlanner walks: goal_refused then holds
  /// why, and plan is the plan to plan.nearest_goal.
  struct Result {
    long frame = 0;
    predmap::PredictionMapSet::ConstPtr set;
    predmap::RobotPose goal;
    predmap::Plan plan;
    std::string goal_refused;
    std::string error;
  };

  /// Starts the thread. With o.goal_given false it waits for setGoal() before planning.
  explicit PlanWorker(const PlannerOptions& o);
  ~PlanWorker();  // stops and joins; a plan in progress is finished first
  PlanWorker(const PlanWorker&) = delete;
  PlanWorker& operator=(const PlanWorker&) = delete;

  /// From the pipeline's thread: the maps of a frame, to plan on next. Never waits for a plan.
  void post(const predmap::PredictionMapSet::ConstPtr& set, long frame);
  /// From any thread: a new goal; the newest set is planned again for it.
  void setGoal(const predmap::RobotPose& goal);
  /// The newest result, if it is newer than the count `seen` (which it then advances).
  bool latest(long& seen, Result& out) const;
  /// Waits (at most timeout) until nothing is waiting to be planned and no plan runs;
  /// false on timeout.
  bool drain(std::chrono::milliseconds timeout);
  /// One line for the status output: "found, 12 footsteps, cost 13.0, 512 expansions,
  /// 3.1 ms", "none (REASON), ..." or "error: WHAT".
  static std::string describe(const Result& r);

private:
  void loop();
  Result planOn(const predmap::PredictionMapSet::ConstPtr& set, long frame,
                const predmap::RobotPose& goal);

  const PlannerOptions options_;
  predmap::FootstepPlanner planner_;  // used by the thread only
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  predmap::PredictionMapSet::ConstPtr newest_;  // the set to plan on (kept for new goals)
  long newest_frame_ = 0;
  predmap::RobotPose goal_;
  bool have_goal_ = false, pending_ = false, busy_ = false, stop_ = false;
  Result result_;
  long results_ = 0;
  std::thread thread_;  // last: started when everything above is ready
};

}  // namespace predmap_apps
