#include "plan_worker.h"

#include <predmap/common/error.h>

#include <cmath>
#include <cstdio>

namespace predmap_apps {

PlanWorker::PlanWorker(const PlannerOptions& o)
    : options_(o), planner_(o.params), goal_(o.goal), have_goal_(o.goal_given) {
  thread_ = std::thread([this] { loop(); });
}

PlanWorker::~PlanWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void PlanWorker::post(const predmap::PredictionMapSet::ConstPtr& set, long frame) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    newest_ = set;
    newest_frame_ = frame;
    pending_ = have_goal_;
  }
  wake_.notify_one();
}

void PlanWorker::setGoal(const predmap::RobotPose& goal) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    goal_ = goal;
    have_goal_ = true;
    pending_ = newest_ != nullptr;
  }
  wake_.notify_one();
}

bool PlanWorker::latest(long& seen, Result& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (results_ <= seen) return false;
  seen = results_;
  out = result_;
  return true;
}

bool PlanWorker::drain(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_.wait_for(lock, timeout, [this] { return !pending_ && !busy_; });
}

void PlanWorker::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || pending_; });
    if (stop_) return;
    const predmap::PredictionMapSet::ConstPtr set = newest_;
    const long frame = newest_frame_;
    const predmap::RobotPose goal = goal_;
    pending_ = false;
    busy_ = true;
    lock.unlock();
    Result r = planOn(set, frame, goal);
    lock.lock();
    result_ = std::move(r);
    ++results_;
    busy_ = false;
    if (!pending_) idle_.notify_all();
  }
}

PlanWorker::Result PlanWorker::planOn(const predmap::PredictionMapSet::ConstPtr& set, long frame,
                                      const predmap::RobotPose& goal) {
  Result r;
  r.frame = frame;
  r.set = set;
  r.goal = goal;
  try {
    // The robot's own feet, taken as given (a head camera does not see them), their
    // support height from the map.
    const auto [left, right] =
        predmap::FootstepPlanner::feetAt(options_.start, options_.params.robot.stance_width, NAN);
    r.plan = planner_.planFromFeet(set, left, right, goal, set->stamp());
    if (r.plan.status == predmap::Plan::Status::GoalNotFoothold && r.plan.has_nearest_goal) {
      r.goal_refused = r.plan.reason;
      const predmap::RobotPose nearest = r.plan.nearest_goal;
      r.plan = planner_.planFromFeet(set, left, right, nearest, set->stamp());
      r.plan.has_nearest_goal = true;
      r.plan.nearest_goal = nearest;
    }
  } catch (const predmap::Error& e) {
    r.error = e.what();
  }
  return r;
}

std::string PlanWorker::describe(const Result& r) {
  if (!r.error.empty()) return "error: " + r.error;
  char text[160];
  std::snprintf(text, sizeof text, "%zu footsteps, cost %.1f, %ld expansions, %.1f ms",
                r.plan.footsteps.size(), r.plan.cost, r.plan.expansions, r.plan.planning_ms);
  std::string toward;
  if (!r.goal_refused.empty()) {
    char at[64];
    std::snprintf(at, sizeof at, "(%.2f, %.2f)", r.plan.nearest_goal.x, r.plan.nearest_goal.y);
    toward = "toward " + std::string(at) + " (the goal: " + r.goal_refused + "): ";
  }
  return toward + (r.plan.found() ? std::string("found, ") : "none (" + r.plan.reason + "), ") +
         text;
}

}  // namespace predmap_apps
