#include <predmap/common/error.h>
#include <predmap/sim/simulation.h>
#include <predmap/tracking/motion_predictor.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

using namespace predmap;

namespace {

constexpr float g = sim::Simulation::kGravity;

// Observes object 0 of a scene for `frames` frames at `fps` from t0, with Gaussian
// centroid noise (the grid's centroid jitter).
TrackHistory observe(const sim::Scene& scene, int frames, double fps, double t0, float noise,
                     std::uint32_t seed) {
  const sim::Simulation sim(scene);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.f, noise > 0.f ? noise : 1.f);
  TrackHistory h;
  for (int k = 0; k < frames; ++k) {
    const double t = t0 + k / fps;
    Eigen::Vector2f p = sim.state(0, t).position.head<2>();
    if (noise > 0.f) p += Eigen::Vector2f(n(rng), n(rng));
    h.push_back({t, p});
  }
  return h;
}

sim::Scene slidingBox(const Eigen::Vector2f& v, float mu) {
  sim::Scene s;
  sim::Primitive box = sim::Primitive::box({1.f, 0.5f, 0.1f}, {0.3f, 0.3f, 0.2f});
  box.motion = sim::Motion::sliding(v, mu);
  s.objects.push_back(box);
  return s;
}

TEST(MotionPredictor, ExactParabolaAndStoppingPointWithoutNoise) {
  const float v = 1.2f, mu = 0.3f;
  const TrackHistory h = observe(slidingBox({v, 0.f}, mu), 10, 30.0, 0.0, 0.f, 1);
  MotionModel m;
  MotionPredictor().fit(h, m);
  ASSERT_EQ(m.kind, MotionModel::Kind::Parabolic);
  EXPECT_NEAR(m.A, -0.5 * mu * g, 1e-3);
  EXPECT_NEAR(m.direction.x(), 1.f, 1e-5f);
  const float stop = 1.f + v * v / (2.f * mu * g);
  EXPECT_NEAR(m.stopPoint().x(), stop, 1e-3f);
  EXPECT_NEAR(m.predict(100.0).x(), stop, 1e-3f);
  EXPECT_EQ(m.velocity(100.0).norm(), 0.f);
  EXPECT_TRUE(m.dynamic());
}

TEST(MotionPredictor, NeverMovesBackwards) {
  const TrackHistory h = observe(slidingBox({0.f, -0.8f}, 0.4f), 10, 30.0, 0.0, 0.003f, 5);
  MotionModel m;
  MotionPredictor().fit(h, m);
  float last = m.predict(m.t_ref).dot(m.direction);
  for (double t = m.t_ref; t < m.t_ref + 10.0; t += 0.05) {
    const float s = m.predict(t).dot(m.direction);
    ASSERT_GE(s, last - 1e-6f) << t;
    last = s;
  }
}

// The paper's Fig. 8 setting: a 0.3 s window at 30 fps, boxes sliding with friction
// 0.2-0.6 from 0.5-2 m/s in four directions, 2 mm of centroid noise (the centroid of a
// box's ~200 cells on the 2 cm grid jitters far less than one cell).
TEST(MotionPredictor, StoppingPointsOfSlidingBoxes) {
  std::vector<float> errors;
  std::uint32_t seed = 1;
  for (float mu : {0.2f, 0.3f, 0.4f, 0.5f, 0.6f})
    for (float v : {0.5f, 1.f, 1.5f, 2.f})
      for (float heading : {0.f, 1.f, 2.5f, 4.f}) {
        const Eigen::Vector2f vel = v * Eigen::Vector2f(std::cos(heading), std::sin(heading));
        const sim::Scene scene = slidingBox(vel, mu);
        const TrackHistory h = observe(scene, 10, 30.0, 0.0, 0.002f, seed++);
        MotionModel m;
        MotionPredictor().fit(h, m);
        const Eigen::Vector2f truth = sim::Simulation(scene).state(0, 30.0).position.head<2>();
        errors.push_back((m.predict(30.0) - truth).norm());
      }
  std::sort(errors.begin(), errors.end());
  const float median = errors[errors.size() / 2], worst = errors.back();
  EXPECT_LE(median, 0.10f);
  EXPECT_LE(worst, 0.20f);
  std::cout << "stopping-point error over " << errors.size() << " boxes: median " << median
            << " m, worst " << worst << " m\n";
  RecordProperty("median_stop_error_m", std::to_string(median));
  RecordProperty("worst_stop_error_m", std::to_string(worst));
}

// Rolling balls at near constant speed (rolling resistance 0.0005: a hard ball on a hard
// floor), tracked for 1 s: 5 s ahead the linear fallback stays within 0.15 m,
// and the pure parabola, fitted to the same noisy window, does worse (the paper's Fig. 9).
TEST(MotionPredictor, RollingBallsTakeTheLinearModel) {
  double err_lin = 0.0, err_par = 0.0, worst_lin = 0.0;
  int n = 0;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    sim::Scene scene;
    sim::Primitive ball = sim::Primitive::sphere({1.f, 0.f, 0.12f}, 0.12f);
    const float heading = 0.3f * seed;
    ball.motion = sim::Motion::rolling((0.4f + 0.015f * seed) * Eigen::Vector2f(std::cos(heading), std::sin(heading)), 0.0005f);
    scene.objects.push_back(ball);
    const TrackHistory h = observe(scene, 30, 30.0, 0.0, 0.003f, seed);
    const Eigen::Vector2f truth = sim::Simulation(scene).state(0, h.back().stamp + 5.0).position.head<2>();
    MotionModel lin, par;
    MotionPredictor().fit(h, lin);
    MotionPredictor().fitParabolic(h, par);
    EXPECT_EQ(lin.kind, MotionModel::Kind::Linear) << seed;
    const double el = (lin.predict(h.back().stamp + 5.0) - truth).norm();
    const double ep = (par.predict(h.back().stamp + 5.0) - truth).norm();
    err_lin += el, err_par += ep, worst_lin = std::max(worst_lin, el), ++n;
  }
  EXPECT_LE(worst_lin, 0.15);
  EXPECT_LT(err_lin / n, err_par / n);
  std::cout << "rolling balls, 5 s ahead: linear fallback mean " << err_lin / n << " m (worst "
            << worst_lin << " m), parabola only mean " << err_par / n << " m\n";
}

TEST(MotionPredictor, StaticAndShortTracks) {
  MotionPredictor p;
  MotionModel m;
  TrackHistory h;
  p.fit(h, m);
  EXPECT_EQ(m.kind, MotionModel::Kind::None);
  h.push_back({0.0, {1.f, 2.f}});
  p.fit(h, m);
  EXPECT_EQ(m.kind, MotionModel::Kind::None);  // a single frame: no prediction
  EXPECT_FALSE(m.dynamic());
  std::mt19937 rng(3);
  std::normal_distribution<float> jitter(0.f, 0.004f);
  for (int k = 1; k < 10; ++k) h.push_back({k / 30.0, {1.f + jitter(rng), 2.f + jitter(rng)}});
  p.fit(h, m);
  EXPECT_EQ(m.kind, MotionModel::Kind::Static);
  EXPECT_FALSE(m.dynamic());
  EXPECT_NEAR(m.predict(10.0).x(), 1.f, 0.01f);
  EXPECT_EQ(m.velocity(10.0).norm(), 0.f);
}

TEST(MotionPredictor, UncertaintyGrowsWithTheHorizon) {
  const TrackHistory h = observe(slidingBox({0.f, 1.f}, 0.05f), 10, 30.0, 0.0, 0.003f, 2);
  MotionModel m;
  MotionPredictor().fit(h, m);
  ASSERT_TRUE(m.dynamic());
  const float r0 = m.uncertainty(m.t_ref), r1 = m.uncertainty(m.t_ref + 1.0), r5 = m.uncertainty(m.t_ref + 5.0);
  EXPECT_GT(r0, 0.f);
  EXPECT_LT(r0, r1);
  EXPECT_LE(r1, r5);
}

TEST(MotionPredictor, BadStampsAndValuesAreErrors) {
  TrackHistory h = {{0.0, {0.f, 0.f}}, {0.1, {0.1f, 0.f}}, {0.1, {0.2f, 0.f}}};
  MotionModel m;
  try {
    MotionPredictor().fit(h, m);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sample 2 at 0.1 s follows 0.1 s"), std::string::npos) << e.what();
  }
  h[2].stamp = 0.05;  // backwards
  EXPECT_THROW(MotionPredictor().fit(h, m), Error);
  h[2] = {0.2, {NAN, 0.f}};
  EXPECT_THROW(MotionPredictor().fit(h, m), Error);
  MotionPredictor::Parameters p;
  p.min_frames = 1;
  EXPECT_THROW(MotionPredictor bad(p), Error);
}

}  // namespace
