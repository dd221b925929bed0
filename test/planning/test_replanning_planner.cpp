// ReplanningPlanner: what a replan keeps (the steps lifted by then), when the current plan
// stays (it still holds in the new maps) and when it is replaced, stopping when there is no
// plan, bad input; and the closed loop in the simulator on the presets, through the walking
// camera, against the simulator's truth.
#include <predmap/common/error.h>
#include <predmap/planning/replanning_planner.h>
#include <predmap/sim/execution.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>

#include <iostream>

#include "eval/closed_loop.h"
#include "planning/planning_helpers.h"

using namespace predmap;
using predmap_test::observe;
using predmap_test::taskGoal;
using predmap_test::taskStart;

namespace {

// fig5's frame with the objects replaced: a static scene of its own.
sim::Scenario sceneWith(const std::vector<sim::Primitive>& objects) {
  sim::Scenario sc = sim::fig5Scenario();
  sc.scene.objects = objects;
  return sc;
}

ReplanningPlanner::Parameters testParameters() {
  return predmap_eval::closedLoopPlanner(FootstepPlanner::Mode::Prediction);
}

ReplanningPlanner started(const ReplanningPlanner::Parameters& p = testParameters()) {
  ReplanningPlanner r(p);
  const auto [l, rf] = FootstepPlanner::feetAt(taskStart(), p.planner.robot.stance_width, NAN);
  r.start(l, rf, taskGoal(), 0.0);
  return r;
}

// The maps of sc's first frames on a top view whose floor beyond x (m) is unseen (the head
// camera's far edge).
PredictionMapSet::ConstPtr unseenBeyond(const sim::Scenario& sc, float x) {
  const sim::Simulation sim(sc.scene);
  HeightGrid near = sim::renderTopView(sim.sceneAt(0.0), sc.grid).heights;
  for (int r = 0; r < near.geometry().rows(); ++r)
    for (int c = 0; c < near.geometry().cols(); ++c)
      if (near.geometry().cellCentre(Index(r, c)).x() > x) near.data()(r, c) = HeightGrid::kUnknown;
  PipelineConfig config;
  config.grid = sc.grid;
  Pipeline pipeline(config);
  PredictionMapSet::ConstPtr set;
  for (int f = 0; f <= 6; ++f) set = pipeline.update(near, f / 30.0);
  return set;
}

bool touches(const std::vector<Footstep>& walk, const sim::Primitive& box) {
  for (const Footstep& f : walk)
    if (sim::footprintContains(box, {f.x, f.y})) return true;
  return false;
}

}  // namespace

TEST(ReplanningPlanner, KeepsAPlanThatHoldsAndReplacesOneThatDoesNot) {
  const auto open = observe(sceneWith({}), 0.2);
  const sim::Primitive block = sim::Primitive::box({2.3f, 0.f, 0.3f}, {0.3f, 0.6f, 0.6f});
  const auto blocked = observe(sceneWith({block}), 0.2);
  ReplanningPlanner r = started();
  EXPECT_FALSE(r.endsAtGoal());

  ASSERT_EQ(r.replan(open, 1.0), ReplanningPlanner::Status::Replanned) << r.lastPlan().reason;
  EXPECT_TRUE(r.endsAtGoal());
  EXPECT_EQ(r.replans(), 1);
  const std::vector<Footstep> first = r.footsteps();
  ASSERT_GE(first.size(), 12u);
  EXPECT_NEAR(first[0].z, 0.f, 0.01f) << "the start feet's support height is filled in";
  const double dur = r.parameters().planner.robot.step_duration;
  EXPECT_NEAR(first[2].time, 1.0 + dur, 1e-9) << "the first step lifts at the replan";
  for (std::size_t k = 2; k < first.size(); ++k) EXPECT_GT(first[k].time, first[k - 1].time);

  // The same world a little later: the plan holds, it is kept as it is (no search).
  EXPECT_EQ(r.replan(open, 1.5), ReplanningPlanner::Status::Kept);
  EXPECT_EQ(r.replans(), 1);
  ASSERT_EQ(r.footsteps().size(), first.size());
  for (std::size_t k = 0; k < first.size(); ++k) EXPECT_EQ(r.footsteps()[k].time, first[k].time);

  // A block appears on the path: the steps lifted by now stay, the rest goes around it.
  const double now = first[4].time - 0.5 * dur;  // steps 2, 3 landed, step 4 in the air
  EXPECT_TRUE(touches(first, block));
  ASSERT_EQ(r.replan(blocked, now), ReplanningPlanner::Status::Replanned) << r.lastPlan().reason;
  const std::vector<Footstep>& second = r.footsteps();
  for (std::size_t k = 0; k <= 4; ++k) {
    EXPECT_EQ(second[k].x, first[k].x) << k;
    EXPECT_EQ(second[k].time, first[k].time) << k;
  }
  EXPECT_NEAR(second[5].time, first[4].time + dur, 1e-9);
  EXPECT_FALSE(touches(second, block));
  EXPECT_TRUE(r.endsAtGoal());
  sim::Scenario truth = sceneWith({block});
  EXPECT_FALSE(sim::executePlan(truth.scene, second, r.parameters().planner.robot).collided);

  // The robot's feet and arrival follow the walk's times.
  const auto [l, rf] = r.feetAt(first[3].time);
  EXPECT_EQ(l.foot, Foot::Left);
  EXPECT_EQ(rf.foot, Foot::Right);
  EXPECT_TRUE(l.time == first[3].time || rf.time == first[3].time);
  EXPECT_EQ(r.landedBy(first[3].time).size(), 4u);
  EXPECT_FALSE(r.arrived(now));
  EXPECT_TRUE(r.arrived(second.back().time));
  EXPECT_EQ(r.replan(blocked, second.back().time), ReplanningPlanner::Status::AtGoal);
}

TEST(ReplanningPlanner, StopsWithoutAPlanAndWalksOnWhenOneAppears) {
  // A wall across the whole grid: no way to the goal.
  const auto walled =
      observe(sceneWith({sim::Primitive::box({2.3f, 0.f, 0.4f}, {0.3f, 4.2f, 0.8f})}), 0.2);
  const auto open = observe(sceneWith({}), 0.2);
  ReplanningPlanner::Parameters p = testParameters();
  p.planner.max_expansions = 3000;
  ReplanningPlanner r = started(p);
  ASSERT_EQ(r.replan(open, 1.0), ReplanningPlanner::Status::Replanned);
  const double now = r.footsteps()[3].time - 0.1;  // step 3 in the air
  EXPECT_EQ(r.replan(walled, now), ReplanningPlanner::Status::Stopped);
  EXPECT_FALSE(r.lastPlan().found());
  EXPECT_FALSE(r.lastPlan().reason.empty());
  EXPECT_EQ(r.stops(), 1);
  EXPECT_EQ(r.footsteps().size(), 4u) << "the walk ends after the step in the air";
  EXPECT_FALSE(r.endsAtGoal());
  // Later, standing, the way is open again: the first new step lifts now.
  ASSERT_EQ(r.replan(open, now + 2.0), ReplanningPlanner::Status::Replanned);
  EXPECT_NEAR(r.footsteps()[4].time, now + 2.0 + p.planner.robot.step_duration, 1e-9);
  EXPECT_TRUE(r.endsAtGoal());
}

// Each search with too small a budget to reach the goal (6 expansions, 3 m of open floor)
// leaves the way to the state nearest the goal it reached. The robot stands while its
// searches fail, for walk_on_after (2 s: a passing object may clear the way), then walks
// that way and searches again from there, instead of standing where it is for good, and so
// arrives. With walk_on_after infinite it never walks on.
TEST(ReplanningPlanner, WalksOnWhenItsSearchRunsOutFarFromTheGoal) {
  const auto open = observe(sceneWith({}), 0.2);
  ReplanningPlanner::Parameters p = testParameters();
  p.planner.max_expansions = 6;
  ReplanningPlanner r = started(p);
  EXPECT_EQ(r.replan(open, 0.5), ReplanningPlanner::Status::Stopped);
  EXPECT_EQ(r.replan(open, 2.4), ReplanningPlanner::Status::Stopped) << "1.9 s of failures";
  EXPECT_EQ(r.stops(), 2);
  EXPECT_GT(r.lastPlan().partial.size(), 2u) << "a way nearer was there";
  ASSERT_EQ(r.replan(open, 2.5), ReplanningPlanner::Status::Approaching) << r.lastPlan().reason;
  EXPECT_EQ(r.lastPlan().status, Plan::Status::BudgetExhausted);
  EXPECT_NE(r.lastPlan().reason.find("walking on"), std::string::npos) << r.lastPlan().reason;
  EXPECT_FALSE(r.endsAtGoal());
  EXPECT_EQ(r.stops(), 2);
  const float start_distance = taskGoal().x - taskStart().x;
  const auto distance = [&] {
    const auto& w = r.footsteps();
    return std::hypot(0.5f * (w[w.size() - 1].x + w[w.size() - 2].x) - taskGoal().x,
                      0.5f * (w[w.size() - 1].y + w[w.size() - 2].y) - taskGoal().y);
  };
  EXPECT_LT(distance(), start_distance - 0.3f);
  double t = 2.5;
  for (int k = 0; k < 40 && !r.arrived(t); ++k) {
    t += 0.5;
    const auto status = r.replan(open, t);
    ASSERT_NE(status, ReplanningPlanner::Status::Stopped) << t << ": " << r.lastPlan().reason;
  }
  EXPECT_TRUE(r.arrived(t)) << "at " << t << " s, " << distance() << " m from the goal";
  EXPECT_FALSE(sim::executePlan(sceneWith({}).scene, r.footsteps(), p.planner.robot).collided);

  p.walk_on_after = INFINITY;
  ReplanningPlanner never = started(p);
  for (double s = 0.5; s < 10.0; s += 0.5)
    ASSERT_EQ(never.replan(open, s), ReplanningPlanner::Status::Stopped) << s;
}

// A goal 8 m away, beyond the grid (x up to 4.5 m): the walk heads for a pose on the way,
// approach_distance (2.5 m) ahead, facing the goal; once the maps' grid holds the goal (a
// grid that moved on), the walk is replanned to the goal itself.
TEST(ReplanningPlanner, HeadsForAGoalBeyondTheGrid) {
  const sim::Scenario sc = sceneWith({});
  const auto open = observe(sc, 0.2);
  const auto p = testParameters();
  ReplanningPlanner r(p);
  const auto [l, rf] = FootstepPlanner::feetAt(taskStart(), p.planner.robot.stance_width, NAN);
  r.start(l, rf, RobotPose{8.f, 0.2f, 0.f}, 0.0);
  ASSERT_EQ(r.replan(open, 1.0), ReplanningPlanner::Status::Approaching) << r.lastPlan().reason;
  EXPECT_FALSE(r.endsAtGoal());
  const auto [el, er] = r.feetAt(100.0);
  const float x = 0.5f * (el.x + er.x);
  EXPECT_NEAR(x, taskStart().x + 2.5f, 0.2f);
  EXPECT_LT(x, sc.grid.origin().x() + sc.grid.length().x());
  // Kept while it holds.
  EXPECT_EQ(r.replan(open, 1.1), ReplanningPlanner::Status::Approaching);
  // Further on: a grid moved 2 m along x (2.5-6.5 m) still ends before the goal; one that
  // reaches 8.5 m holds it, and the walk is replanned to the goal itself.
  const double later = r.footsteps().back().time + 0.1;
  sim::Scenario moved = sc;
  moved.grid = sc.grid.moved(Index(0, 100));
  EXPECT_EQ(r.replan(observe(moved, 0.2), later), ReplanningPlanner::Status::Approaching);
  moved.grid = GridGeometry(Position(2.5f, -2.f), 0.02f, 200, 300);
  ASSERT_EQ(r.replan(observe(moved, 0.2), later + 0.1), ReplanningPlanner::Status::Replanned)
      << r.lastPlan().reason;
  EXPECT_TRUE(r.endsAtGoal());
  ReplanningPlanner::Parameters bad = p;
  bad.approach_distance = 0.1f;
  EXPECT_THROW(ReplanningPlanner{bad}, Error);
}

TEST(ReplanningPlanner, WalksTowardAGoalItCannotSeeYet) {
  // The floor beyond x = 3.2 m unseen (the head camera's far edge): the goal at 3.65 does
  // not fit, the walk heads for the nearest pose that does; once the floor there is seen,
  // the walk is replanned to the goal itself.
  const sim::Scenario sc = sceneWith({});
  const PredictionMapSet::ConstPtr partial = unseenBeyond(sc, 3.2f);
  const auto open = observe(sc, 0.2);

  ReplanningPlanner r = started();
  ASSERT_EQ(r.replan(partial, 1.0), ReplanningPlanner::Status::Approaching) << r.lastPlan().reason;
  EXPECT_FALSE(r.endsAtGoal());
  EXPECT_FALSE(r.arrived(100.0));
  const Footstep& end = r.footsteps().back();
  EXPECT_GT(end.x, 2.5f);
  EXPECT_LT(end.x, 3.3f);
  // The approach is kept while it holds and the goal still does not fit.
  EXPECT_EQ(r.replan(partial, 1.2), ReplanningPlanner::Status::Approaching);
  ASSERT_EQ(r.replan(open, 2.0), ReplanningPlanner::Status::Replanned) << r.lastPlan().reason;
  EXPECT_TRUE(r.endsAtGoal());
  EXPECT_NEAR(r.footsteps().back().x, taskGoal().x, 0.2f);
}

// The goal unseen (floor beyond x = 3.2 m unknown) and a budget too small (6 expansions) for
// the search toward the nearest pose that fits: the robot stands for walk_on_after, then
// walks the way that search reached toward that pose, and once the floor is seen, it
// arrives. (Before, the goal's search had run no steps, left no way, and it stood for good.)
TEST(ReplanningPlanner, WalksOnTowardAnUnseenGoalWhenThatSearchRunsOut) {
  const sim::Scenario sc = sceneWith({});
  const PredictionMapSet::ConstPtr unseen = unseenBeyond(sc, 3.2f);

  ReplanningPlanner::Parameters p = testParameters();
  p.planner.max_expansions = 6;
  ReplanningPlanner r = started(p);
  ASSERT_EQ(r.replan(unseen, 0.5), ReplanningPlanner::Status::Stopped);
  ASSERT_EQ(r.lastPlan().status, Plan::Status::GoalNotFoothold) << r.lastPlan().reason;
  ASSERT_TRUE(r.lastPlan().has_nearest_goal);
  const float toward_x = r.lastPlan().nearest_goal.x;
  EXPECT_LT(toward_x, 3.3f);
  EXPECT_GT(r.lastPlan().partial.size(), 2u) << "the search toward it reached a way nearer";
  EXPECT_EQ(r.lastPlan().expansions, 6) << "that search's";
  EXPECT_NE(r.lastPlan().reason.find("toward it: no path within the budget"), std::string::npos)
      << r.lastPlan().reason;
  ASSERT_EQ(r.replan(unseen, 2.5), ReplanningPlanner::Status::Approaching) << r.lastPlan().reason;
  EXPECT_NE(r.lastPlan().reason.find("walking on"), std::string::npos) << r.lastPlan().reason;
  const auto reached_x = [&] {
    const auto& w = r.footsteps();
    return 0.5f * (w[w.size() - 1].x + w[w.size() - 2].x);
  };
  EXPECT_GT(reached_x(), taskStart().x + 0.3f);
  double t = 2.5;
  for (; t < 6.0; t += 0.5) r.replan(unseen, t);
  EXPECT_GT(reached_x(), taskStart().x + 0.3f) << "it stays nearer";
  const auto open = observe(sc, 0.2);
  for (int k = 0; k < 60 && !r.arrived(t); ++k) r.replan(open, t += 0.5);
  EXPECT_TRUE(r.arrived(t)) << "at " << t << " s: " << r.lastPlan().reason;
  EXPECT_FALSE(sim::executePlan(sc.scene, r.footsteps(), p.planner.robot).collided);
}

TEST(ReplanningPlanner, CommittedStepsStayWhateverTheNewMaps) {
  ReplanningPlanner::Parameters p = testParameters();
  p.committed_steps = 2;
  const auto open = observe(sceneWith({}), 0.2);
  const auto blocked =
      observe(sceneWith({sim::Primitive::box({2.3f, 0.f, 0.3f}, {0.3f, 0.6f, 0.6f})}), 0.2);
  ReplanningPlanner r = started(p);
  ASSERT_EQ(r.replan(open, 1.0), ReplanningPlanner::Status::Replanned);
  const std::vector<Footstep> first = r.footsteps();
  ASSERT_EQ(r.replan(blocked, 1.0), ReplanningPlanner::Status::Replanned);
  // Nothing has lifted at 1.0 (the first step lifts then: it is in the air), + 2 committed.
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(r.footsteps()[k].x, first[k].x) << k;
}

TEST(ReplanningPlanner, BadInput) {
  ReplanningPlanner::Parameters p;
  p.committed_steps = -1;
  EXPECT_THROW(ReplanningPlanner{p}, Error);
  p.committed_steps = 0;
  p.walk_on_after = -1.0;
  EXPECT_THROW(ReplanningPlanner{p}, Error);
  p.walk_on_after = NAN;
  EXPECT_THROW(ReplanningPlanner{p}, Error);
  p.walk_on_after = INFINITY;  // never
  EXPECT_NO_THROW(ReplanningPlanner{p});
  p.planner.max_expansions = 0;
  EXPECT_THROW(ReplanningPlanner{p}, Error);
  const auto set = observe(sceneWith({}), 0.2);
  ReplanningPlanner r;
  EXPECT_THROW(r.replan(set, 1.0), Error);  // before start()
  EXPECT_THROW(r.feetAt(1.0), Error);
  auto [l, rf] = FootstepPlanner::feetAt(taskStart(), 0.2f, NAN);
  Footstep bad = l;
  bad.x = NAN;
  EXPECT_THROW(r.start(bad, rf, taskGoal(), 0.0), Error);
  EXPECT_THROW(r.start(l, rf, {NAN, 0.f, 0.f}, 0.0), Error);
  EXPECT_THROW(r.start(l, rf, taskGoal(), INFINITY), Error);
  r.start(l, rf, taskGoal(), 0.0);
  EXPECT_THROW(r.replan(nullptr, 1.0), Error);
  EXPECT_THROW(r.replan(set, NAN), Error);
  ASSERT_EQ(r.replan(set, 1.0), ReplanningPlanner::Status::Replanned);
  const std::size_t n = r.footsteps().size();
  try {
    r.replan(set, 0.5);
    FAIL() << "time went backwards";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("before the previous replan"), std::string::npos)
        << e.what();
  }
  // Feet outside the map are the planner's error; the walk stays as it was. (A goal
  // outside is approached: HeadsForAGoalBeyondTheGrid.)
  Footstep far_l = l, far_r = rf;
  far_l.x = far_r.x = 40.f;
  r.start(far_l, far_r, {41.f, 0.f, 0.f}, 0.0);
  EXPECT_THROW(r.replan(set, 1.0), Error);
  EXPECT_EQ(r.footsteps().size(), 2u);
  EXPECT_GT(n, 2u);
}

// The robot walks the presets, replanning every frame on what its head camera sees as it
// walks (and, as the lower bound, on true top views); the walk is played against the truth.
// One test per camera walk: each takes minutes under the sanitizers.
namespace {
void walkWithoutCollision(const sim::Scenario& sc, predmap_eval::InputPath path,
                          predmap_eval::ClosedLoopSettings s = {}) {
  s.path = path;
  const predmap_eval::ClosedLoopResult r = predmap_eval::walkClosedLoop(sc, s);
  std::cout << sc.name << ", " << predmap_eval::pathName(path) << ": "
            << (r.arrived ? "arrived at " + std::to_string(r.arrival_time) + " s"
                          : std::string("not arrived"))
            << ", " << r.walk.size() << " footsteps, " << r.searches << " searches, " << r.kept
            << " kept, " << r.stops << " stops"
            << (r.execution.collided ? ", collision: " + r.execution.what : "") << "\n";
  EXPECT_TRUE(r.arrived) << sc.name << ", " << predmap_eval::pathName(path);
  EXPECT_FALSE(r.execution.collided)
      << sc.name << ", " << predmap_eval::pathName(path) << ": " << r.execution.what;
}
}  // namespace

// The gap walk runs the same code (more of it: 55 searches) under the sanitizers.
#ifdef PREDMAP_SANITIZED
#define SKIP_UNDER_SANITIZERS() GTEST_SKIP() << "as the gap walk; run in Release builds"
#else
#define SKIP_UNDER_SANITIZERS() (void)0
#endif
TEST(ReplanningPlanner, ClosedLoopWalksThePresetsOnTopViews) {
  SKIP_UNDER_SANITIZERS();
  for (const auto& sc : {sim::gapScenario(), sim::oncomingScenario(), sim::crossingScenario()})
    walkWithoutCollision(sc, predmap_eval::InputPath::TopView);
}
TEST(ReplanningPlanner, ClosedLoopWalksGapThroughTheCamera) {
  walkWithoutCollision(sim::gapScenario(), predmap_eval::InputPath::Camera);
}
TEST(ReplanningPlanner, ClosedLoopWalksOncomingThroughTheCamera) {
  SKIP_UNDER_SANITIZERS();
  walkWithoutCollision(sim::oncomingScenario(), predmap_eval::InputPath::Camera);
}
TEST(ReplanningPlanner, ClosedLoopWalksCrossingThroughTheCamera) {
  SKIP_UNDER_SANITIZERS();
  walkWithoutCollision(sim::crossingScenario(), predmap_eval::InputPath::Camera);
}

// The walk scenario's 6 m hall through the camera, on a grid that follows the robot: the
// goal lies beyond the first grid (it ends at 4.5 m), so the robot heads for a pose on the
// way (ReplanningPlanner's approach_distance) and replans on the moved grid until the goal is
// in it; a box slides across and a ball rolls toward it on the way.
TEST(ReplanningPlanner, ClosedLoopWalksTheHallOnAFollowingGrid) {
  SKIP_UNDER_SANITIZERS();
  const sim::Scenario hall = sim::walkScenario();
  predmap_eval::ClosedLoopSettings s;
  s.goal = RobotPose{hall.goal.x(), hall.goal.y(), 0.f};
  s.follow = true;
  s.time_limit = 40.0;
  walkWithoutCollision(hall, predmap_eval::InputPath::Camera, s);
}
