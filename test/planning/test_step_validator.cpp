// StepValidator: a foot that lifts from where the robot stands (Lift::Standing) against one
// that lifts from a planned landing, next to a post, and the plans that start there.
#include <predmap/planning/footstep_planner.h>
#include <predmap/planning/step_validator.h>
#include <predmap/sim/execution.h>

#include <gtest/gtest.h>

#include "planning/planning_helpers.h"

using namespace predmap;
using predmap_test::observe;

namespace {
// fig5's frame with one 0.5 m post, 0.2 x 0.2 m, at (2.0, 0): x 1.9 - 2.1, y -0.1 - 0.1.
sim::Scenario postScene() {
  sim::Scenario sc = sim::fig5Scenario();
  sc.scene.objects = {sim::Primitive::box({2.0f, 0.f, 0.25f}, {0.2f, 0.2f, 0.5f})};
  return sc;
}
}  // namespace

// A foot that stands 2 cm from a post (a newer map may show one nearer than when the foot
// landed) can lift, though the swing's 4 cm growth meets the post: the robot stands there
// anyway. A planned landing there, or a lift from it, keeps the growth. A standing foot
// whose front cells the map shows as the post's (a map a cell off) lifts away from it, not
// over it.
TEST(StepValidator, AFootStandingBesideAPostCanLiftFromIt) {
  const PredictionMapSet::ConstPtr set = observe(postScene(), 0.2);
  FootstepPlanner::Parameters p;
  p.initial_weight = p.heuristic_weight = 6.f;  // one greedy pass, as the planner tests
  StepValidator v;
  v.prepare(*set, p.robot, p.edge_margin, true);
  const float toe = 1.9f - 0.02f;  // the sole's front edge, 2 cm before the post
  const Footstep right{Foot::Right, toe - 0.5f * p.robot.foot_length, 0.f, 0.f, 0.f, 1.0};
  const Footstep left{Foot::Left, right.x, 0.2f, 0.f, 0.f, 1.0};
  const Footstep back{Foot::Right, right.x - 0.2f, -0.05f, 0.f, 0.f, 1.8};  // away from it
  using Lift = StepValidator::Lift;
  EXPECT_FALSE(v.swingClear(right, back, left.z, 1.0, 1.8, Lift::Planned));
  EXPECT_TRUE(v.swingClear(right, back, left.z, 1.0, 1.8, Lift::Standing));
  Footstep landing = right;
  EXPECT_FALSE(v.accept(left, back, landing, 1.0, 1.8, Lift::Standing))
      << "a landing keeps the foothold's margin";
  Footstep touching = right;
  touching.x += 0.03f;  // its front cells are the post's
  EXPECT_FALSE(v.swingClear(touching, back, left.z, 1.0, 1.8, Lift::Planned));
  EXPECT_TRUE(v.swingClear(touching, back, left.z, 1.0, 1.8, Lift::Standing));
  const Footstep over{Foot::Right, 2.0f, -0.05f, 0.f, 0.f, 1.8};  // onto the post's top
  EXPECT_FALSE(v.swingClear(touching, over, left.z, 1.0, 1.8, Lift::Standing));
  Footstep beside{Foot::Right, touching.x + 0.05f, -0.24f, 0.f, 0.f, 1.8};  // along its side
  EXPECT_FALSE(v.swingClear(touching, beside, left.z, 1.0, 1.8, Lift::Standing));

  // Planned from those feet, the right foot lifts from where it stands (before, no plan:
  // every plan must lift it), and the walk is collision-free against the truth.
  FootstepPlanner planner(p);
  const Plan plan = planner.planFromFeet(set, left, right, {2.5f, 0.45f, 0.f}, set->stamp());
  ASSERT_TRUE(plan.found()) << plan.reason;
  EXPECT_FALSE(sim::executePlan(postScene().scene, plan.footsteps, p.robot).collided);
  // Its later steps are checked as every plan's: it holds from its start feet.
  StepValidator check;
  check.prepare(*set, p.robot, p.edge_margin, true);
  EXPECT_TRUE(check.walkHolds(plan.footsteps[0], plan.footsteps[1], plan.footsteps.data() + 2,
                              plan.footsteps.data() + plan.footsteps.size(), 0.0, nullptr,
                              Lift::Standing));
}
