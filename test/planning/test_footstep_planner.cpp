// FootstepPlanner on the paper's scenarios, executed against the simulator's truth, and
// its handling of bad input.
#include <predmap/common/error.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/execution.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "planning/planning_helpers.h"
#include "test_helpers.h"

using namespace predmap;
using predmap_test::observe;
using predmap_test::taskGoal;
using predmap_test::taskStart;

namespace {

struct Outcome {
  Plan plan;
  sim::ExecutionResult exec;
};

// One greedy pass (w = 6) bounded by expansions, not time: deterministic, and sanitizer
// builds get the same plans.
FootstepPlanner::Parameters testParameters(FootstepPlanner::Mode mode) {
  FootstepPlanner::Parameters p;
  p.mode = mode;
  p.initial_weight = p.heuristic_weight = 6.f;
  return p;
}

Outcome planAndRun(const sim::Scenario& sc, const PredictionMapSet::ConstPtr& set,
                   FootstepPlanner::Mode mode) {
  const FootstepPlanner::Parameters p = testParameters(mode);
  FootstepPlanner planner(p);
  Outcome o;
  o.plan = planner.plan(set, taskStart(), taskGoal());
  if (o.plan.found()) o.exec = sim::executePlan(sc.scene, o.plan.footsteps, p.robot);
  std::cout << sc.name << (mode == FootstepPlanner::Mode::Static ? " static" : " prediction")
            << ": " << (o.plan.found() ? "found" : o.plan.reason) << ", " << o.plan.footsteps.size()
            << " footsteps, " << o.plan.expansions << " expansions, " << o.plan.planning_ms << " ms"
            << (o.exec.collided ? ", collides: " + o.exec.what : "") << "\n";
  return o;
}

float maxAbsY(const Plan& p) {
  float m = 0.f;
  for (const auto& f : p.footsteps) m = std::max(m, std::abs(f.y));
  return m;
}

}  // namespace

TEST(FootstepPlanner, OpenFloorWalksStraightToTheGoal) {
  sim::Scenario sc = sim::fig5Scenario();
  sc.scene.objects.clear();
  const auto set = observe(sc, 0.2);
  FootstepPlanner planner;
  const Plan plan = planner.plan(set, taskStart(), taskGoal());
  ASSERT_TRUE(plan.found()) << plan.reason;
  // 3 m at up to 0.3 m per step (less the goal tolerance): at least 9 steps, no detour.
  EXPECT_GE(plan.footsteps.size(), 11u);
  EXPECT_LE(plan.footsteps.size(), 26u);
  EXPECT_LT(maxAbsY(plan), 0.25f);
  for (std::size_t k = 1; k < plan.footsteps.size(); ++k) {
    EXPECT_NE(plan.footsteps[k].foot, plan.footsteps[k - 1].foot);  // feet alternate
    EXPECT_GE(plan.footsteps[k].time, plan.footsteps[k - 1].time);
    EXPECT_NEAR(plan.footsteps[k].z, 0.f, 0.01f);
  }
  EXPECT_GT(plan.expansions, 0);
}

TEST(FootstepPlanner, ExecutionCheckSeesACollision) {
  // The oncoming ball alone (its flat box removed); the plan of the empty floor, played
  // against it, meets the ball.
  sim::Scenario ball = sim::oncomingScenario();
  ball.scene.objects.erase(ball.scene.objects.begin());
  sim::Scenario empty = ball;
  empty.scene.objects.clear();
  const auto set = observe(empty, 0.2);
  FootstepPlanner planner;
  const Plan plan = planner.plan(set, taskStart(), taskGoal(), 1.0);
  ASSERT_TRUE(plan.found());
  const auto exec = sim::executePlan(ball.scene, plan.footsteps, planner.getParameters().robot);
  EXPECT_TRUE(exec.collided);
  EXPECT_NE(exec.what.find("moving object 0"), std::string::npos) << exec.what;
  EXPECT_FALSE(
      sim::executePlan(empty.scene, plan.footsteps, planner.getParameters().robot).collided);
}

TEST(FootstepPlanner, GapStaticCollidesPredictionStepsOverTheBar) {
  const sim::Scenario sc = sim::gapScenario();
  const auto set = observe(sc, 1.0);
  const Outcome st = planAndRun(sc, set, FootstepPlanner::Mode::Static);
  const Outcome pr = planAndRun(sc, set, FootstepPlanner::Mode::Prediction);
  ASSERT_TRUE(st.plan.found()) << st.plan.reason;
  ASSERT_TRUE(pr.plan.found()) << pr.plan.reason;
  EXPECT_TRUE(st.exec.collided) << "the static plan should meet the ball stopping in the gap";
  bool through_gap = false;
  for (const auto& f : st.plan.footsteps)
    through_gap = through_gap || (std::abs(f.x - 2.2f) < 0.2f && std::abs(f.y) < 0.25f);
  EXPECT_TRUE(through_gap) << "the static plan should go through the gap";
  EXPECT_FALSE(pr.exec.collided) << pr.exec.what;
  // Over the low bar at y = 0.55 .. 1.25: a foot crosses x = 2.2 there.
  bool over_bar = false;
  for (std::size_t k = 2; k < pr.plan.footsteps.size(); ++k) {
    const auto& a = pr.plan.footsteps[k - 2];
    const auto& b = pr.plan.footsteps[k];
    if (a.x < 2.2f && b.x > 2.2f && a.y > 0.5f && b.y > 0.5f && a.y < 1.3f && b.y < 1.3f)
      over_bar = true;
  }
  EXPECT_TRUE(over_bar);
}

TEST(FootstepPlanner, OncomingAvoidsTheBall) {
  const sim::Scenario sc = sim::oncomingScenario();
  const auto set = observe(sc, 1.0);
  const Outcome st = planAndRun(sc, set, FootstepPlanner::Mode::Static);
  const Outcome pr = planAndRun(sc, set, FootstepPlanner::Mode::Prediction);
  ASSERT_TRUE(pr.plan.found()) << pr.plan.reason;
  EXPECT_FALSE(pr.exec.collided) << pr.exec.what;
  // The static planner sees the ball where it is now, in the corridor: a wall in its map,
  // with no way around it (the prediction planner knows the ball will have rolled past).
  EXPECT_EQ(st.plan.status, Plan::Status::Unreachable) << st.plan.reason;
}

TEST(FootstepPlanner, CrossingAvoidsTheSlidingBoxes) {
  const sim::Scenario sc = sim::crossingScenario();
  const auto set = observe(sc, 0.5);
  const Outcome pr = planAndRun(sc, set, FootstepPlanner::Mode::Prediction);
  ASSERT_TRUE(pr.plan.found()) << pr.plan.reason;
  EXPECT_FALSE(pr.exec.collided) << pr.exec.what;
  // The static plan swings a foot through a box predicted to slide across its way (the
  // set's occupancy over each swing's interval); the prediction planner shortens a step to
  // let it pass, and none of its swings or stances meets a predicted box.
  const Outcome st = planAndRun(sc, set, FootstepPlanner::Mode::Static);
  ASSERT_TRUE(st.plan.found()) << st.plan.reason;
  const double dt = RobotModel().step_duration;
  const auto blockedSteps = [&](const Plan& plan) {
    int blocked = 0;
    for (std::size_t k = 2; k < plan.footsteps.size(); ++k) {
      const Footstep& from = plan.footsteps[k - 2];
      const Footstep& to = plan.footsteps[k];
      bool hit = false;
      for (float a = 0.f; a <= 1.f + 1e-6f && !hit; a += 0.1f)  // the sole along the swing
        for (float dx = -0.1f; dx <= 0.1f + 1e-6f && !hit; dx += 0.02f)
          for (float dy = -0.06f; dy <= 0.06f + 1e-6f && !hit; dy += 0.02f) {
            const Position p(from.x + a * (to.x - from.x) + dx, from.y + a * (to.y - from.y) + dy);
            hit = !set->isFree(p, to.time - dt, a < 1.f ? to.time : to.time + dt);
          }
      blocked += hit;
    }
    return blocked;
  };
  EXPECT_GT(blockedSteps(st.plan), 0);
  EXPECT_EQ(blockedSteps(pr.plan), 0);
}

TEST(FootstepPlanner, BadInput) {
  const sim::Scenario sc = sim::gapScenario();
  const auto set = observe(sc, 0.1);
  FootstepPlanner planner;
  EXPECT_THROW(planner.plan(nullptr, taskStart(), taskGoal()), Error);
  EXPECT_THROW(planner.plan(set, {-3.f, 0.f, 0.f}, taskGoal()), Error);  // start outside the map
  EXPECT_THROW(planner.plan(set, taskStart(), {9.f, 0.f, 0.f}), Error);  // goal outside
  EXPECT_THROW(planner.plan(set, taskStart(), {3.f, 0.f, NAN}), Error);
  EXPECT_THROW(planner.plan(set, taskStart(), taskGoal(), NAN), Error);
  // A start that is not a foothold: on the rolling ball.
  Plan p = planner.plan(set, {3.65f, 0.f, 0.f}, taskGoal());
  EXPECT_EQ(p.status, Plan::Status::StartNotFoothold);
  EXPECT_FALSE(p.reason.empty());
  // A goal that is not on a planar region: the low bar (0.04 m deep), with a tolerance that
  // leaves no stance beside it (the default 0.15 m reaches the floor on either side).
  FootstepPlanner::Parameters close;
  close.goal_tolerance = 0.05f;
  p = FootstepPlanner(close).plan(set, taskStart(), {2.2f, 0.9f, 0.f});
  EXPECT_EQ(p.status, Plan::Status::GoalNotFoothold);
  // A map set with zero maps.
  EXPECT_THROW(planner.plan(std::make_shared<PredictionMapSet>(), taskStart(), taskGoal()), Error);
  // A zero budget is a parameter error; a tiny one ends the search with a reason.
  FootstepPlanner::Parameters bad;
  bad.time_budget_ms = 0.0;
  EXPECT_THROW(FootstepPlanner{bad}, Error);
  bad = {};
  bad.max_expansions = 0;
  EXPECT_THROW(FootstepPlanner{bad}, Error);
  bad = {};
  bad.robot.step_duration = -1.0;
  EXPECT_THROW(FootstepPlanner{bad}, Error);
  FootstepPlanner::Parameters tiny;
  tiny.max_expansions = 3;
  p = FootstepPlanner(tiny).plan(set, taskStart(), {3.65f, -1.2f, 0.f});
  EXPECT_EQ(p.status, Plan::Status::BudgetExhausted);
  EXPECT_EQ(p.expansions, 3);
  EXPECT_NE(p.reason.find("budget (3 expansions"), std::string::npos) << p.reason;
  // The default budget is the expansion count alone (no wall-clock limit), so a plan is the
  // same on every machine: twice the same plan, step for step.
  EXPECT_TRUE(std::isinf(FootstepPlanner::Parameters().time_budget_ms));
  const Plan a = FootstepPlanner().plan(set, taskStart(), {3.65f, -1.2f, 0.f});
  const Plan b = FootstepPlanner().plan(set, taskStart(), {3.65f, -1.2f, 0.f});
  ASSERT_TRUE(a.found()) << a.reason;
  EXPECT_EQ(a.expansions, b.expansions);
  ASSERT_EQ(a.footsteps.size(), b.footsteps.size());
  for (std::size_t i = 0; i < a.footsteps.size(); ++i)
    EXPECT_EQ(a.footsteps[i].x, b.footsteps[i].x) << i;
  // A wall-clock limit stays available; an infinite one is the default, a NaN an error.
  bad = {};
  bad.time_budget_ms = NAN;
  EXPECT_THROW(FootstepPlanner{bad}, Error);
}

// Through the camera (fig5, the default head camera, 12 frames): the cells under the
// robot's feet at x = 0.65 are outside the camera's view. plan() refuses that start;
// planFromFeet takes the feet as given, puts them on the floor's support height, and walks
// to the far goal.
TEST(FootstepPlanner, PlansFromFeetTheCameraCannotSee) {
  const sim::Scenario sc = sim::fig5Scenario();
  PipelineConfig config;
  config.grid = sc.grid;
  Pipeline pipeline(config);
  const PredictionMapSet::ConstPtr set = predmap_test::runCamera(pipeline, sc, 12, 30.0);
  ASSERT_TRUE(std::isnan(set->height(Position(0.56f, 0.1f), set->stamp())))
      << "the heels are out of view";
  FootstepPlanner planner;
  // The goal 0.2 m right of (3.0, 0), where the ball may come to rest after 0.4 s seen (its
  // early-stop entry covers every stance within the tolerance of (3.0, 0) from the arrival on).
  const RobotPose start{0.65f, 0.f, 0.f}, goal{3.0f, -0.2f, 0.f};
  EXPECT_EQ(planner.plan(set, start, goal).status, Plan::Status::StartNotFoothold);
  const Footstep left{Foot::Left, 0.65f, 0.1f, NAN, 0.f, 0.0},
      right{Foot::Right, 0.65f, -0.1f, NAN, 0.f, 0.0};
  const Plan plan = planner.planFromFeet(set, left, right, goal, set->stamp());
  ASSERT_TRUE(plan.found()) << plan.reason;
  EXPECT_GT(plan.footsteps.size(), 8u);
  // The given feet stand on the floor's support height; later steps on the floor or on the
  // 0.1 m box beside the path.
  EXPECT_NEAR(plan.footsteps.front().z, 0.f, 0.03f);
  for (const Footstep& f : plan.footsteps) EXPECT_LT(std::abs(f.z), 0.12f);
  const Footstep& last = plan.footsteps.back();
  EXPECT_LT(std::hypot(last.x - goal.x, last.y - goal.y), 0.3f);
  // The feet must be finite and inside the map.
  Footstep bad = left;
  bad.x = NAN;
  EXPECT_THROW(planner.planFromFeet(set, bad, right, goal, set->stamp()), Error);
  bad.x = -5.f;
  EXPECT_THROW(planner.planFromFeet(set, bad, right, goal, set->stamp()), Error);
}

// A goal the map does not know, or not a foothold: the reason says which, and names the
// nearest goal whose feet fit (or that none within 1 m does).
TEST(FootstepPlanner, AnUnfitGoalNamesTheNearestOneThatFits) {
  const PredictionMapSet::ConstPtr set = predmap_test::observe(sim::gapScenario(), 1.0);
  FootstepPlanner planner;
  FootstepPlanner::Parameters close;  // no stance within it is off the bar
  close.goal_tolerance = 0.05f;
  const Plan on_bar =
      FootstepPlanner(close).plan(set, RobotPose{0.65f, 0.f, 0.f}, RobotPose{2.2f, 0.9f, 0.f});
  ASSERT_EQ(on_bar.status, Plan::Status::GoalNotFoothold);
  EXPECT_NE(on_bar.reason.find("planar region"), std::string::npos) << on_bar.reason;
  EXPECT_NE(on_bar.reason.find("the nearest goal whose feet fit: ("), std::string::npos)
      << on_bar.reason;
  // The grid with a hole: the goal's cells unknown, ground around it.
  HeightGrid heights = sim::renderTopView(sim::Scene(), sim::gapScenario().grid).heights;
  Index c;
  ASSERT_TRUE(heights.geometry().index(Position(3.0f, 0.f), c));
  for (int r = c.row - 20; r <= c.row + 20; ++r)
    for (int k = c.col - 20; k <= c.col + 20; ++k) heights(r, k) = HeightGrid::kUnknown;
  PipelineConfig config;
  config.grid = heights.geometry();
  Pipeline pipeline(config);
  const auto hole = pipeline.update(heights, 0.0);
  const Plan unknown = planner.plan(hole, RobotPose{0.65f, 0.f, 0.f}, RobotPose{3.0f, 0.f, 0.f});
  ASSERT_EQ(unknown.status, Plan::Status::GoalNotFoothold);
  EXPECT_NE(unknown.reason.find("cells are unknown"), std::string::npos) << unknown.reason;
  EXPECT_NE(unknown.reason.find("nearest goal whose feet fit: ("), std::string::npos)
      << unknown.reason;
  // The same pose, for a program to walk to: outside the 0.8 m hole, within 1 m of the goal.
  ASSERT_TRUE(unknown.has_nearest_goal);
  char named[64];
  std::snprintf(named, sizeof named, "(%.2f, %.2f)", unknown.nearest_goal.x,
                unknown.nearest_goal.y);
  EXPECT_NE(unknown.reason.find(named), std::string::npos) << named << " vs " << unknown.reason;
  const float d = std::hypot(unknown.nearest_goal.x - 3.0f, unknown.nearest_goal.y - 0.f);
  EXPECT_GT(d, 0.4f);
  EXPECT_LE(d, 1.0f);
  ASSERT_TRUE(on_bar.has_nearest_goal);  // the reason names one, so the field holds it
  const float bar = std::hypot(on_bar.nearest_goal.x - 2.2f, on_bar.nearest_goal.y - 0.9f);
  EXPECT_GT(bar, 0.f);
  EXPECT_LE(bar, 1.0f);
}

namespace {
// fig5's frame with the objects replaced.
sim::Scenario sceneWith(const std::vector<sim::Primitive>& objects) {
  sim::Scenario sc = sim::fig5Scenario();
  sc.scene.objects = objects;
  return sc;
}
}  // namespace

// The goal check asks what the search asks: any stance within goal_tolerance of the goal
// (a post beside the goal's exact left foot does not refuse it), from the earliest time the
// robot can be there (a ball that rolls onto the goal long after the robot has arrived
// does not refuse it in prediction mode; the static planner keeps the horizon check).
TEST(FootstepPlanner, TheGoalCheckTakesTheToleranceAndTheArrivalTime) {
  const RobotPose start{0.65f, 0.f, 0.f};
  {
    const sim::Primitive post = sim::Primitive::box({2.0f, 0.2f, 0.3f}, {0.2f, 0.2f, 0.6f});
    const sim::Scenario sc = sceneWith({post});
    const auto set = observe(sc, 0.2);
    FootstepPlanner planner(testParameters(FootstepPlanner::Mode::Prediction));
    const RobotPose goal{2.0f, 0.f, 0.f};
    const auto [l, r] = FootstepPlanner::feetAt(goal, 0.2f);
    ASSERT_FALSE(checkFoothold(*set, Sole(Position(l.x, l.y), l.yaw), set->horizon(), 0.f).ok())
        << "the exact left goal foot is beside the post";
    const Plan plan = planner.plan(set, start, goal);
    ASSERT_TRUE(plan.found()) << plan.reason;
    const Footstep& a = plan.footsteps.back();
    const Footstep& b = plan.footsteps[plan.footsteps.size() - 2];
    EXPECT_LE(std::hypot(0.5f * (a.x + b.x) - goal.x, 0.5f * (a.y + b.y) - goal.y), 0.15f + 1e-4f);
    EXPECT_FALSE(sim::executePlan(sc.scene, plan.footsteps, RobotModel()).collided);
    // A goal on the post's top stays refused, with the reason.
    EXPECT_EQ(planner.plan(set, start, RobotPose{2.0f, 0.2f, 0.f}).status,
              Plan::Status::GoalNotFoothold);
  }
  // A ball rolling across the path toward the goal at 0.25 m/s (rolling resistance 0.001):
  // it is predicted over the goal's left foot at the horizon (11 s) and reaches it at about
  // 6.8 s; the robot stands there from about 2 s and has left the goal's cells by 5 s.
  sim::Primitive ball = sim::Primitive::sphere({1.4f, 1.8f, 0.12f}, 0.12f);
  ball.motion = sim::Motion::rolling({0.f, -0.25f}, 0.001f);
  const sim::Scenario sc = sceneWith({ball});
  const auto set = observe(sc, 1.0);
  const RobotPose goal{1.4f, 0.f, 0.f};
  FootstepPlanner prediction(testParameters(FootstepPlanner::Mode::Prediction));
  const auto [l, r] = FootstepPlanner::feetAt(goal, 0.2f);
  ASSERT_FALSE(checkFoothold(*set, Sole(Position(l.x, l.y), l.yaw), set->horizon(), 0.f).ok())
      << "the ball is predicted over the goal at the horizon";
  ASSERT_TRUE(checkFoothold(*set, Sole(Position(l.x, l.y), l.yaw), set->stamp() + 2.0, 0.f).ok());
  const Plan plan = prediction.plan(set, start, goal, set->stamp());
  ASSERT_TRUE(plan.found()) << plan.reason;
  const sim::ExecutionResult exec = sim::executePlan(sc.scene, plan.footsteps, RobotModel());
  EXPECT_FALSE(exec.collided) << exec.what;
  const Plan st = FootstepPlanner(testParameters(FootstepPlanner::Mode::Static))
                      .plan(set, start, goal, set->stamp());
  EXPECT_EQ(st.status, Plan::Status::GoalNotFoothold) << st.reason;
  EXPECT_NE(st.reason.find("a predicted object is there"), std::string::npos) << st.reason;
}

namespace {
// The index of the first step of plan (after its two start feet) that fails in maps, each
// step checked in the map of its time from the feet before it; plan's size if none does.
std::size_t firstFailingStep(const PredictionMapSet& maps, const FootstepPlanner::Parameters& p,
                             const std::vector<Footstep>& plan) {
  StepValidator v;
  v.prepare(maps, p.robot, p.edge_margin, p.mode == FootstepPlanner::Mode::Prediction);
  for (std::size_t k = 2; k < plan.size(); ++k) {
    Footstep landing = plan[k];
    if (!v.accept(plan[k - 1], plan[k - 2], landing, landing.time - p.robot.step_duration,
                  landing.time))
      return k;
  }
  return plan.size();
}
}  // namespace

// The gap scene a frame later, with a small box that appeared on the plan's fifth step
// made on the frame before (a moving object's new prediction does the same, but where
// depends on the tracker's noise). The repair searches from the same feet but ends where
// it can step back onto the old plan and the rest of it holds (here after a detour of a
// few steps), in fewer expansions than a full search (160 against 243); every step holds
// in the new maps and the walk is collision-free against the truth.
TEST(FootstepPlanner, RepairEndsOnTheOldPlanWhereItHoldsAgain) {
  const sim::Scenario sc = sim::gapScenario();
  FootstepPlanner::Parameters p = testParameters(FootstepPlanner::Mode::Prediction);
  p.max_expansions = 5000;  // the closed loop's
  FootstepPlanner planner(p);
  const auto [left, right] = FootstepPlanner::feetAt(taskStart(), p.robot.stance_width, NAN);
  const double t = 1.0;
  const auto before = observe(sc, t);
  const Plan old = planner.planFromFeet(before, left, right, taskGoal(), t);
  ASSERT_TRUE(old.found()) << old.reason;
  sim::Scenario changed = sc;
  ASSERT_GT(old.footsteps.size(), 10u);
  const Footstep& on = old.footsteps[6];
  changed.scene.objects.push_back(sim::Primitive::box({on.x, on.y, 0.05f}, {0.12f, 0.12f, 0.1f}));
  const auto after = observe(changed, t + 1.0 / 30);
  const std::size_t blocked = firstFailingStep(*after, p, old.footsteps);
  ASSERT_LT(blocked, old.footsteps.size()) << "the old plan should fail in the new maps";
  const std::vector<Footstep> rest(old.footsteps.begin() + 2, old.footsteps.end());

  const Plan full = planner.planFromFeet(after, left, right, taskGoal(), t);
  const Plan repaired = planner.repairFromFeet(after, left, right, taskGoal(), t, rest);
  ASSERT_TRUE(full.found()) << full.reason;
  ASSERT_TRUE(repaired.found()) << repaired.reason;
  std::cout << "old plan: " << old.footsteps.size() << " footsteps, step " << blocked
            << " blocked; full search " << full.expansions << " expansions, " << full.planning_ms
            << " ms; repair " << repaired.expansions << " expansions, " << repaired.planning_ms
            << " ms, " << repaired.footsteps.size() << " footsteps\n";
  EXPECT_LT(repaired.expansions, full.expansions);
  EXPECT_FALSE(full.rejoined);
  ASSERT_TRUE(repaired.rejoined);
  EXPECT_GT(repaired.rejoined_from, 2u) << "a detour first";
  const std::vector<Footstep>& walk = repaired.footsteps;
  EXPECT_EQ(firstFailingStep(*after, p, walk), walk.size()) << "every step holds";
  for (std::size_t k = 3; k < walk.size(); ++k) {
    EXPECT_NE(walk[k].foot, walk[k - 1].foot) << k;
    EXPECT_NEAR(walk[k].time - walk[k - 1].time, p.robot.step_duration, 1e-9) << k;
  }
  // It ends with the old plan's last steps, in place (their times may have moved).
  const Footstep& a = walk.back();
  const Footstep& b = old.footsteps.back();
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_FALSE(sim::executePlan(changed.scene, walk, p.robot).collided);

  // A rest that holds from the first step: the repair is the old plan, found at once.
  const Plan same = planner.repairFromFeet(before, left, right, taskGoal(), t, rest);
  ASSERT_TRUE(same.found());
  EXPECT_EQ(same.expansions, 1);
  EXPECT_TRUE(same.rejoined);
  EXPECT_EQ(same.rejoined_from, 2u);
  ASSERT_EQ(same.footsteps.size(), old.footsteps.size());
  for (std::size_t k = 0; k < old.footsteps.size(); ++k) {
    EXPECT_EQ(same.footsteps[k].x, old.footsteps[k].x) << k;
    EXPECT_EQ(same.footsteps[k].time, old.footsteps[k].time) << k;
  }
  // A rest whose feet do not alternate is never rejoined: the search is planFromFeet's.
  std::vector<Footstep> lefts = rest;
  for (Footstep& f : lefts) f.foot = Foot::Left;
  const Plan plain = planner.repairFromFeet(after, left, right, taskGoal(), t, lefts);
  EXPECT_EQ(plain.expansions, full.expansions);
  EXPECT_FALSE(plain.rejoined);
  // Steps that are not finite are an error naming the rest.
  std::vector<Footstep> bad = rest;
  bad[3].y = NAN;
  try {
    planner.repairFromFeet(after, left, right, taskGoal(), t, bad);
    ADD_FAILURE() << "a NaN step should be an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rest"), std::string::npos) << e.what();
  }
}

// A search that spends its budget far from the goal leaves the way to the state it reached
// nearest the goal (Plan::partial): every step holds, it ends nearer the goal, and no
// predicted object reaches its last two feet from then on (the robot may stand there).
TEST(FootstepPlanner, ABudgetSpentFarFromTheGoalLeavesAWayNearer) {
  FootstepPlanner::Parameters p = testParameters(FootstepPlanner::Mode::Prediction);
  const auto mid = [](const std::vector<Footstep>& w) {
    const Footstep& a = w[w.size() - 1];
    const Footstep& b = w[w.size() - 2];
    return std::hypot(0.5f * (a.x + b.x) - taskGoal().x, 0.5f * (a.y + b.y) - taskGoal().y);
  };
  const float start_distance = taskGoal().x - taskStart().x;
  int partials = 0;
  for (const sim::Scenario& sc :
       {sim::fig5Scenario(), sim::oncomingScenario(), sim::crossingScenario()}) {
    const PredictionMapSet::ConstPtr set = observe(sc, 1.0);
    StepValidator v;
    v.prepare(*set, p.robot, p.edge_margin, true);
    for (const long budget : {3L, 6L, 9L}) {
      p.max_expansions = budget;
      const Plan plan = FootstepPlanner(p).plan(set, taskStart(), taskGoal(), set->stamp());
      SCOPED_TRACE(sc.name + ", budget " + std::to_string(budget));
      if (plan.found()) continue;
      ASSERT_EQ(plan.status, Plan::Status::BudgetExhausted) << plan.reason;
      // The oncoming ball is predicted to roll through the start: the states a small budget
      // reaches are all in its way, and none is taken.
      if (sc.name == "oncoming" && plan.partial.empty()) continue;
      ASSERT_GT(plan.partial.size(), 2u);
      ++partials;
      EXPECT_GE(plan.partial_gain, 1.f);
      EXPECT_LT(mid(plan.partial), start_distance - 0.3f);
      EXPECT_EQ(firstFailingStep(*set, p, plan.partial), plan.partial.size());
      const Footstep& last = plan.partial.back();
      EXPECT_TRUE(v.standClear(last, last.time, 1e9));
      EXPECT_TRUE(v.standClear(plan.partial[plan.partial.size() - 2], last.time, 1e9));
      EXPECT_FALSE(sim::executePlan(sc.scene, plan.partial, p.robot).collided);
    }
  }
  EXPECT_GE(partials, 5);
  // A plan found leaves none.
  p.max_expansions = 60000;
  const Plan found =
      FootstepPlanner(p).plan(observe(sim::fig5Scenario(), 1.0), taskStart(), taskGoal());
  ASSERT_TRUE(found.found());
  EXPECT_TRUE(found.partial.empty());
}
