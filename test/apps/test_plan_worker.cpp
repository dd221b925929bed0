// PlanWorker, the viewer's planner thread: it plans on the newest maps it was given, a new
// goal replans them, refused input is a result with an error, and destruction while a plan
// runs joins cleanly.
#include "plan_worker.h"

#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

using predmap_apps::PlannerOptions;
using predmap_apps::PlanWorker;

namespace {

// The 3 m walking task of the planner's tests, inside the presets' grid.
const predmap::RobotPose kStart{0.65f, 0.f, 0.f}, kGoal{3.65f, 0.f, 0.f};

// The maps of each frame of a scenario's first 0.3 s, as top views.
std::vector<predmap::PredictionMapSet::ConstPtr> observe(const predmap::sim::Scenario& sc) {
  predmap::PipelineConfig c;
  c.grid = sc.grid;
  predmap::Pipeline pipeline(c);
  const predmap::sim::Simulation sim(sc.scene);
  std::vector<predmap::PredictionMapSet::ConstPtr> sets;
  for (int f = 0; f <= 9; ++f)
    sets.push_back(pipeline.update(
        predmap::sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights, f / 30.0));
  return sets;
}

PlanWorker::Result next(PlanWorker& w, long& seen) {
  EXPECT_TRUE(w.drain(std::chrono::seconds(60)));
  PlanWorker::Result r;
  EXPECT_TRUE(w.latest(seen, r));
  return r;
}

}  // namespace

TEST(PlanWorker, PlansTheNewestMapsAndReplansForANewGoal) {
  predmap::sim::Scenario sc = predmap::sim::scenarioByName("crossing");
  sc.scene.objects.clear();  // an open floor: every goal on it has a plan
  const auto sets = observe(sc);
  PlannerOptions o;
  o.start = kStart;
  o.goal = kGoal;
  o.goal_given = true;
  PlanWorker worker(o);
  long seen = 0;
  PlanWorker::Result r;
  EXPECT_FALSE(worker.latest(seen, r)) << "nothing was posted";

  worker.post(sets.back(), 31);
  r = next(worker, seen);
  EXPECT_EQ(r.frame, 31);
  EXPECT_EQ(r.set, sets.back());
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_TRUE(r.plan.found()) << r.plan.reason;
  const predmap::Footstep& last = r.plan.footsteps.back();
  EXPECT_NEAR(last.x, kGoal.x, 0.3f);
  EXPECT_NE(PlanWorker::describe(r).find("found, "), std::string::npos) << PlanWorker::describe(r);
  EXPECT_FALSE(worker.latest(seen, r)) << "no newer result";

  // Posts faster than plans: the newest set is planned, older waiting ones are skipped.
  for (std::size_t k = 0; k < sets.size(); ++k) worker.post(sets[k], static_cast<long>(k + 1));
  r = next(worker, seen);
  EXPECT_EQ(r.frame, static_cast<long>(sets.size()));

  // A new goal replans the newest maps.
  worker.setGoal({kStart.x + 1.0f, 0.f, 0.f});
  r = next(worker, seen);
  EXPECT_EQ(r.frame, static_cast<long>(sets.size()));
  ASSERT_TRUE(r.plan.found()) << r.plan.reason;
  EXPECT_NEAR(r.plan.footsteps.back().x, kStart.x + 1.0f, 0.3f);

  // Refused input is a result with the planner's error, and the thread goes on.
  worker.setGoal({100.f, 0.f, 0.f});
  r = next(worker, seen);
  EXPECT_FALSE(r.error.empty());
  EXPECT_EQ(PlanWorker::describe(r).rfind("error: ", 0), 0u) << PlanWorker::describe(r);
  worker.setGoal(kGoal);
  EXPECT_TRUE(next(worker, seen).plan.found());
}

// A goal on a ball at rest is not a foothold: the worker plans toward the nearest goal that
// fits and says so, with the planner's reason.
TEST(PlanWorker, PlansTowardTheNearestGoalWhenTheGoalIsNoFoothold) {
  predmap::sim::Scenario sc = predmap::sim::scenarioByName("crossing");
  sc.scene.objects = {predmap::sim::Primitive::sphere({2.5f, 0.f, 0.2f}, 0.2f)};
  const auto sets = observe(sc);
  PlannerOptions o;
  o.start = kStart;
  o.goal = {2.5f, 0.f, 0.f};
  o.goal_given = true;
  PlanWorker worker(o);
  long seen = 0;
  worker.post(sets.back(), 1);
  const PlanWorker::Result r = next(worker, seen);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_FALSE(r.goal_refused.empty());
  ASSERT_TRUE(r.plan.found()) << r.plan.reason;
  ASSERT_TRUE(r.plan.has_nearest_goal);
  const float d = std::hypot(r.plan.nearest_goal.x - 2.5f, r.plan.nearest_goal.y);
  EXPECT_GT(d, 0.2f);
  EXPECT_LE(d, 1.0f);
  const predmap::Footstep& last = r.plan.footsteps.back();
  EXPECT_LT(std::hypot(last.x - r.plan.nearest_goal.x, last.y - r.plan.nearest_goal.y), 0.3f);
  const std::string text = PlanWorker::describe(r);
  EXPECT_EQ(text.rfind("toward (", 0), 0u) << text;
  EXPECT_NE(text.find("(the goal: the goal is not on a planar region"), std::string::npos) << text;
  EXPECT_NE(text.find("): found, "), std::string::npos) << text;
}

TEST(PlanWorker, WaitsForAGoalAndJoinsWhilePlanning) {
  const predmap::sim::Scenario sc = predmap::sim::scenarioByName("gap");
  const auto sets = observe(sc);
  PlannerOptions o;  // no --goal: nothing is planned until setGoal
  o.start = kStart;
  long seen = 0;
  PlanWorker::Result r;
  {
    PlanWorker worker(o);
    worker.post(sets.back(), 1);
    EXPECT_TRUE(worker.drain(std::chrono::seconds(10)));
    EXPECT_FALSE(worker.latest(seen, r));
    worker.setGoal(kGoal);
    // Destroyed at once: the plan in progress (if it started) ends, the thread joins.
  }
  PlanWorker worker(o);
  worker.setGoal(kGoal);  // before any maps: waits for them
  EXPECT_TRUE(worker.drain(std::chrono::seconds(10)));
  EXPECT_FALSE(worker.latest(seen, r));
  worker.post(sets.back(), 2);
  r = next(worker, seen);
  EXPECT_EQ(r.frame, 2);
  EXPECT_TRUE(r.error.empty()) << r.error;
}
