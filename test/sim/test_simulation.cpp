#include <predmap/common/error.h>
#include <predmap/sim/simulation.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace predmap::sim;

namespace {

constexpr float g = Simulation::kGravity;

Scene oneObject(const Primitive& p) {
  Scene s;
  s.objects.push_back(p);
  return s;
}

TEST(Simulation, FrictionStopsABoxAtVSquaredOver2MuG) {
  for (const auto& [v, mu] : {std::pair{1.5f, 0.4f}, {0.5f, 0.2f}, {2.f, 0.6f}}) {
    Primitive box = Primitive::box({0.f, 0.f, 0.1f}, {0.2f, 0.2f, 0.2f});
    const Eigen::Vector2f dir = Eigen::Vector2f(1.f, 2.f).normalized();
    box.motion = Motion::sliding(v * dir, mu);
    const Simulation sim(oneObject(box));
    const float expect = v * v / (2.f * mu * g);
    const ObjectState end = sim.state(0, 5.0);
    EXPECT_NEAR(end.position.head<2>().dot(dir), expect, 1e-3f) << v << " " << mu;
    EXPECT_NEAR((end.position.head<2>() - end.position.head<2>().dot(dir) * dir).norm(), 0.f,
                1e-5f);
    EXPECT_EQ(end.velocity.norm(), 0.f);
    EXPECT_FLOAT_EQ(end.position.z(), 0.1f);
    // Never backwards: the distance along the motion only grows.
    float last = -1.f;
    for (const ObjectState& s : sim.trajectory(0, 0.0, 2.0, 0.01)) {
      const float d = s.position.head<2>().dot(dir);
      ASSERT_GE(d, last - 1e-6f);
      last = d;
    }
    // Halfway in time, the constant-deceleration position v t - mu g t^2 / 2.
    const double t = 0.5 * v / (mu * g);
    EXPECT_NEAR(sim.state(0, t).position.head<2>().dot(dir), v * t - 0.5 * mu * g * t * t, 1e-3);
  }
}

TEST(Simulation, BallRollsOnAtNearlyConstantSpeed) {
  Primitive ball = Primitive::sphere({0.f, 0.f, 0.1f}, 0.1f);
  ball.motion = Motion::rolling({0.8f, 0.f}, 0.01f);
  const Simulation sim(oneObject(ball));
  const ObjectState s = sim.state(0, 2.0);
  EXPECT_NEAR(s.velocity.x(), 0.8f - 0.01f * g * 2.f, 1e-4f);
  EXPECT_NEAR(s.position.x(), 0.8f * 2.f - 0.5f * 0.01f * g * 4.f, 1e-3f);
}

TEST(Simulation, BallOnASlopeAcceleratesAsExpected) {
  // A 10 m ramp rising 1 m along +x: tan(theta) = 0.1. A ball released at rest rolls down
  // (toward -x) with (5/7) g sin(theta) along the surface, i.e. (5/7) g sin cos horizontally.
  Scene s;
  s.objects.push_back(Primitive::ramp({0.f, 0.f}, {10.f, 2.f, 1.f}, 0.f));
  Primitive ball = Primitive::sphere({3.f, 0.f, 0.f}, 0.1f);
  ball.motion = Motion::rolling({0.f, 0.f}, 0.f);
  s.objects.push_back(ball);
  const Simulation sim(s);
  const float tan_t = 0.1f, cos_t = 1.f / std::sqrt(1.f + tan_t * tan_t), sin_t = tan_t * cos_t;
  const float a = 5.f / 7.f * g * sin_t * cos_t;
  const ObjectState st = sim.state(1, 1.5);
  EXPECT_NEAR(st.position.x(), 3.f - 0.5f * a * 1.5f * 1.5f, 1e-3f);
  EXPECT_NEAR(st.velocity.x(), -a * 1.5f, 1e-3f);
  // z follows the ramp surface under the centre, plus the radius.
  EXPECT_NEAR(st.position.z(), (st.position.x() + 5.f) * 0.1f + 0.1f, 1e-4f);
  // A ball rolling up decelerates and comes back down.
  Scene up = s;
  up.objects[1].position.x() = -3.f;
  up.objects[1].motion.velocity = {1.f, 0.f};
  const Simulation sim_up(up);
  EXPECT_NEAR(sim_up.state(1, 0.5).velocity.x(), 1.f - a * 0.5f, 1e-3f);
}

TEST(Simulation, BoxOnASlopeSlidesOnlyIfFrictionIsLow) {
  Scene s;
  s.objects.push_back(Primitive::ramp({0.f, 0.f}, {10.f, 2.f, 2.f}, 0.f));  // tan = 0.2
  Primitive box = Primitive::box({2.f, 0.f, 0.1f}, {0.2f, 0.2f, 0.2f});
  box.motion = Motion::sliding({0.f, 0.f}, 0.3f);
  s.objects.push_back(box);
  EXPECT_NEAR(Simulation(s).state(1, 2.0).position.x(), 2.f, 1e-6f);  // mu > tan: stays
  s.objects[1].motion.friction = 0.1f;
  const float tan_t = 0.2f, cos_t = 1.f / std::sqrt(1.f + tan_t * tan_t), sin_t = tan_t * cos_t;
  const float a = g * (sin_t - 0.1f * cos_t) * cos_t;
  EXPECT_NEAR(Simulation(s).state(1, 1.0).position.x(), 2.f - 0.5f * a, 2e-3f);
}

TEST(Simulation, StaticObjectsStayAndBadQueriesThrow) {
  const Primitive box = Primitive::box({1.f, 2.f, 0.1f}, {0.2f, 0.2f, 0.2f});
  const Simulation sim(oneObject(box));
  EXPECT_EQ(sim.state(0, 3.0).position, box.position);
  EXPECT_THROW(sim.state(1, 0.0), predmap::Error);
  EXPECT_THROW(sim.state(0, -1.0), predmap::Error);
  EXPECT_THROW(sim.state(0, std::nan("")), predmap::Error);
  EXPECT_THROW(Simulation(Scene(), 0.0), predmap::Error);
}

TEST(Simulation, TrajectoryMatchesPointQueries) {
  Primitive box = Primitive::box({0.f, 0.f, 0.1f}, {0.2f, 0.2f, 0.2f});
  box.motion = Motion::sliding({1.f, -0.5f}, 0.3f);
  const Simulation sim(oneObject(box));
  const auto traj = sim.trajectory(0, 0.1, 0.6, 0.1);
  ASSERT_EQ(traj.size(), 6u);
  for (const auto& s : traj)
    EXPECT_TRUE(s.position.isApprox(sim.state(0, s.stamp).position, 1e-4f));
}

}  // namespace
