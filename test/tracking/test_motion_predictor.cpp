#include <predmap/common/error.h>
#include <predmap/sim/simulation.h>
#include <predmap/tracking/motion_predictor.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <tuple>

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
  EXPECT_NEAR(m.half_acceleration, -0.5 * mu * g, 1e-3);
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
    ball.motion = sim::Motion::rolling(
        (0.4f + 0.015f * seed) * Eigen::Vector2f(std::cos(heading), std::sin(heading)), 0.0005f);
    scene.objects.push_back(ball);
    const TrackHistory h = observe(scene, 30, 30.0, 0.0, 0.003f, seed);
    const Eigen::Vector2f truth =
        sim::Simulation(scene).state(0, h.back().stamp + 5.0).position.head<2>();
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

// A history as the tracker keeps it: the last second at 30 fps, one sample per 0.1 s before.
TrackHistory thinnedHistory(const TrackHistory& full) {
  TrackHistory h;
  for (const TrackSample& s : full)
    if (full.back().stamp - s.stamp < 1.0 - 1e-6 || h.empty() ||
        s.stamp - h.back().stamp >= 0.1 - 1e-9)
      h.push_back(s);
  return h;
}

sim::Scene rollingBall(const Eigen::Vector2f& v, float c_rr) {
  sim::Scene s;
  sim::Primitive ball = sim::Primitive::sphere({0.5f, 0.f, 0.12f}, 0.12f);
  ball.motion = sim::Motion::rolling(v, c_rr);
  s.objects.push_back(ball);
  return s;
}

// Issue 16 item 1: balls at the random scenes' own rolling resistance (0.005-0.02, 0.05-0.2
// m/s^2) decelerate far too slowly for one second to show; after 4 s the whole track
// does, and the stopping point 10 s on is found. The paper's 1 s window is the baseline.
TEST(MotionPredictor, LongTracksPredictARollingBallTenSecondsAhead) {
  std::vector<double> whole, window;
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    const float heading = 0.7f * seed, c_rr = 0.005f + 0.0005f * seed, v = 0.4f + 0.02f * seed;
    const sim::Scene scene =
        rollingBall(v * Eigen::Vector2f(std::cos(heading), std::sin(heading)), c_rr);
    const TrackHistory full = observe(scene, 121, 30.0, 0.0, 0.004f, seed);  // 4 s
    const TrackHistory h = thinnedHistory(full);
    const TrackHistory last_second(full.end() - 30, full.end());
    const double t = full.back().stamp + 10.0;
    const Eigen::Vector2f truth = sim::Simulation(scene).state(0, t).position.head<2>();
    MotionModel m, w;
    MotionPredictor().fit(h, m, MotionClass::Rolling);
    MotionPredictor().fit(last_second, w, MotionClass::Rolling);
    EXPECT_EQ(m.kind, MotionModel::Kind::Parabolic) << seed;
    EXPECT_NEAR(m.since, 0.0, 1e-9) << seed << ": one motion since the first sample";
    whole.push_back((m.predict(t) - truth).norm());
    window.push_back((w.predict(t) - truth).norm());
  }
  std::sort(whole.begin(), whole.end());
  std::sort(window.begin(), window.end());
  std::cout << "rolling balls 10 s ahead after 4 s: whole track median " << whole[15]
            << " m (worst " << whole.back() << " m), last second only median " << window[15]
            << " m (worst " << window.back() << " m)\n";
  EXPECT_LE(whole[15], 0.10);
  EXPECT_LE(whole.back(), 0.30);
  EXPECT_LT(whole[15], 0.5 * window[15]);
}

// A box at rest for 2 s, then pushed (it slides off at 1.2 m/s, mu 0.2): the samples at
// rest are another motion and stay out of the fit, so the stopping point is the pushed
// box's own.
TEST(MotionPredictor, TheFitStartsWhereTheMotionChanged) {
  TrackHistory full;
  std::mt19937 rng(4);
  std::normal_distribution<float> n(0.f, 0.002f);
  const float v = 1.2f, a = 0.2f * g;
  for (int k = 0; k <= 75; ++k) {  // 2 s at rest, then 0.5 s of sliding
    const double t = k / 30.0, tau = std::max(0.0, t - 2.0);
    const float s = static_cast<float>(v * tau - 0.5 * a * tau * tau);
    full.push_back({t, {1.f + s + n(rng), 0.5f + n(rng)}});
  }
  MotionModel m;
  MotionPredictor().fit(thinnedHistory(full), m, MotionClass::Sliding);
  ASSERT_EQ(m.kind, MotionModel::Kind::Parabolic);
  EXPECT_GE(m.since, 1.5) << "the samples at rest are not part of the motion";
  EXPECT_EQ(m.physics, MotionModel::Physics::Sliding);
  EXPECT_NEAR(m.stopPoint().x(), 1.f + v * v / (2.f * a), 0.05f);
}

// The passive priors: a sliding box seen for 0.3 s takes the sliding prior and stops where
// its friction stops it; a ball takes the rolling prior and is predicted to stop, which a
// free object never is (the line); the data override the shape's guess.
TEST(MotionPredictor, PassiveObjectsDecelerateWithTheirPrior) {
  const TrackHistory box = observe(slidingBox({1.5f, 0.f}, 0.3f), 10, 30.0, 0.0, 0.002f, 7);
  MotionModel m;
  MotionPredictor().fit(box, m, MotionClass::Sliding);
  EXPECT_EQ(m.physics, MotionModel::Physics::Sliding);
  EXPECT_NEAR(m.stopPoint().x(), 1.f + 1.5f * 1.5f / (2.f * 0.3f * g), 0.05f);
  MotionPredictor().fit(box, m, MotionClass::Rolling);  // a dome that slides: the data win
  EXPECT_EQ(m.physics, MotionModel::Physics::Sliding);

  const TrackHistory ball = observe(rollingBall({0.6f, 0.f}, 0.005f), 10, 30.0, 0.0, 0.002f, 8);
  MotionPredictor().fit(ball, m, MotionClass::Rolling);
  EXPECT_EQ(m.physics, MotionModel::Physics::Rolling);
  EXPECT_EQ(m.kind, MotionModel::Kind::Parabolic);
  EXPECT_TRUE(std::isfinite(m.stop_tau)) << "a passive ball stops";
  EXPECT_GT(-2.0 * m.half_acceleration,
            0.0);  // decelerating, gently: a rolling ball's, not a box's
  EXPECT_LT(-2.0 * m.half_acceleration, 0.2);
  MotionPredictor().fit(ball, m, MotionClass::Free);
  EXPECT_EQ(m.kind, MotionModel::Kind::Linear);
  EXPECT_EQ(m.physics, MotionModel::Physics::None);
}

// Issue 16 item 2: balls seen for the paper's 0.3 s, rolling resistance 0.002-0.02 (hard
// floor to carpet) and 0.3-1 m/s: the rolling prior spans the balls' decelerations, so the
// 2 sigma radius holds the true position about 95% of the time at 1, 2 and 5 s, while it is
// still under 10 cm at 1 s. The previous prior (0.05 +- 0.05 m/s^2, narrower than this
// range) holds it for 80-85% here.
TEST(MotionPredictor, ShortBallTracksAreCalibrated) {
  const double horizons[3] = {1.0, 2.0, 5.0};
  int inside[3] = {}, balls = 0;
  std::vector<float> radius_1s;
  for (std::uint32_t seed = 1; seed <= 60; ++seed, ++balls) {
    std::mt19937 rng(seed);
    auto u = [&](float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng); };
    const float heading = u(0.f, 6.28f), c_rr = u(0.002f, 0.02f), v = u(0.3f, 1.f);
    const sim::Scene scene =
        rollingBall(v * Eigen::Vector2f(std::cos(heading), std::sin(heading)), c_rr);
    const TrackHistory h = observe(scene, 10, 30.0, 0.0, 0.002f, seed);
    MotionModel m;
    MotionPredictor().fit(h, m, MotionClass::Rolling);
    for (int k = 0; k < 3; ++k) {
      const double t = m.t_ref + horizons[k];
      inside[k] += (m.predict(t) - sim::Simulation(scene).state(0, t).position.head<2>()).norm() <=
                   m.uncertainty(t);
    }
    radius_1s.push_back(m.uncertainty(m.t_ref + 1.0));
  }
  std::sort(radius_1s.begin(), radius_1s.end());
  for (int k = 0; k < 3; ++k) {
    std::cout << horizons[k] << " s: " << inside[k] << " / " << balls << " within 2 sigma\n";
    EXPECT_GE(inside[k], 0.9 * balls) << horizons[k] << " s";
  }
  EXPECT_LT(radius_1s[radius_1s.size() / 2], 0.1f)
      << "calibrated by its spread, not by a huge radius";
}

TEST(MotionPredictor, BadLongHorizonParametersAreErrors) {
  for (int which = 0; which < 8; ++which) {
    MotionPredictor::Parameters p;
    switch (which) {
      case 0: p.window = 0.0; break;
      case 1: p.recency = NAN; break;
      case 2: p.change_ratio = 0.5f; break;
      case 3: p.noise_floor = 0.f; break;
      case 4: p.sliding_deceleration = -1.f; break;
      case 5: p.rolling_sigma = 0.f; break;
      case 6: p.shape_odds = INFINITY; break;
      case 7: p.sliding_sigma = NAN; break;
    }
    EXPECT_THROW(MotionPredictor bad(p), Error) << which;
  }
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
  // An exact static track is still uncertain by the noise floor, and by how far the
  // tracked point may be from the centre (MotionModel::view_sigma).
  TrackHistory exact;
  for (int k = 0; k < 10; ++k) exact.push_back({k / 30.0, {1.f, 2.f}});
  p.fit(exact, m);
  ASSERT_EQ(m.kind, MotionModel::Kind::Static);
  EXPECT_NEAR(m.uncertainty(10.0), 2.f * p.getParameters().noise_floor, 1e-6f);
  m.view_sigma = 0.05;
  EXPECT_GT(m.uncertainty(10.0), 0.1f);
}

// A tracked point that jumps with its object's outline (pcl_grabber_sequence's thin object:
// 3 frames at 4 fps, 3-5 cm apart, back and forth across its axis) is spread beyond the
// static distance but follows no line: static. The same spread along a line, even with
// the grid's millimetre jitter, moves.
TEST(MotionPredictor, AnOutlineThatJumpsDoesNotMove) {
  MotionPredictor p;
  MotionModel m;
  const TrackHistory jumps = {
      {0.0, {1.4387f, 0.1035f}}, {0.254471, {1.4499f, 0.1334f}}, {0.518183, {1.4238f, 0.1642f}}};
  p.fit(jumps, m);
  EXPECT_EQ(m.kind, MotionModel::Kind::Static);
  EXPECT_NEAR(m.origin.y(), 0.1337f, 1e-3f);  // at their mean
  EXPECT_GT(m.uncertainty(10.0), 0.04f);      // ... as uncertain as they are spread
  // The thin object's next frames: still static.
  TrackHistory longer = jumps;
  for (const auto& [t, x, y] : {std::tuple<double, float, float>{0.77, 1.435f, 0.115f},
                                {1.02, 1.446f, 0.150f},
                                {1.27, 1.429f, 0.128f}})
    longer.push_back({t, {x, y}});
  p.fit(longer, m);
  EXPECT_EQ(m.kind, MotionModel::Kind::Static);
  // A ball rolling at 0.2 m/s seen at 4 fps, 2 mm jitter: three frames suffice.
  std::mt19937 rng(5);
  std::normal_distribution<float> jitter(0.f, 0.002f);
  TrackHistory rolls;
  for (int k = 0; k < 3; ++k)
    rolls.push_back({k * 0.25, {1.f + 0.2f * k * 0.25f + jitter(rng), 0.5f + jitter(rng)}});
  p.fit(rolls, m);
  EXPECT_TRUE(m.dynamic());
  EXPECT_NEAR(m.velocity(0.5).x(), 0.2f, 0.03f);
}

// A tracked point that drifts 2.5 cm in a second with +-1.5 cm of jitter (an object whose
// outline the online map fills in while the camera shakes): spread beyond the static
// distance, and the drift is significant over 30 frames, but a line that travels less than
// twice the static distance does not move. The same jitter on 10 cm of travel moves.
TEST(MotionPredictor, ADriftOfAFewCentimetresDoesNotMove) {
  MotionPredictor p;
  MotionModel m;
  for (const float travel : {0.025f, 0.10f}) {
    TrackHistory h;
    for (int k = 0; k < 30; ++k) {
      const float jitter = (k % 3 - 1) * 0.015f;
      h.push_back({k / 30.0, {1.f + travel * k / 29.f + jitter, 0.5f - jitter}});
    }
    p.fit(h, m);
    EXPECT_EQ(m.dynamic(), travel > 0.05f) << travel;
  }
}

TEST(MotionPredictor, UncertaintyGrowsWithTheHorizon) {
  const TrackHistory h = observe(slidingBox({0.f, 1.f}, 0.05f), 10, 30.0, 0.0, 0.003f, 2);
  MotionModel m;
  MotionPredictor().fit(h, m);
  ASSERT_TRUE(m.dynamic());
  const float r0 = m.uncertainty(m.t_ref), r1 = m.uncertainty(m.t_ref + 1.0),
              r5 = m.uncertainty(m.t_ref + 5.0);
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
    EXPECT_NE(std::string(e.what()).find("sample 2 at 0.1 s follows 0.1 s"), std::string::npos)
        << e.what();
  }
  h[2].stamp = 0.05;  // backwards
  EXPECT_THROW(MotionPredictor().fit(h, m), Error);
  h[2] = {0.2, {NAN, 0.f}};
  EXPECT_THROW(MotionPredictor().fit(h, m), Error);
  MotionPredictor::Parameters p;
  p.min_frames = 1;
  EXPECT_THROW(MotionPredictor bad(p), Error);
}

// Found by the pipeline fuzzer: stamps far apart overflow the fit's sums (tau^2). Such a
// track gets no passive prior (its likelihood is NaN) and a finite model or the line.
TEST(MotionPredictor, AbsurdStampsGiveAFiniteModel) {
  for (const double step : {1e100, 1e160, 1e200}) {
    TrackHistory h;
    for (int k = 0; k < 12; ++k) h.push_back({k * step, {0.1f * k, 0.01f * (k % 3)}});
    for (const MotionClass cls : {MotionClass::Free, MotionClass::Sliding, MotionClass::Rolling}) {
      MotionModel m;
      MotionPredictor().fit(h, m, cls);
      EXPECT_TRUE(m.predict(h.back().stamp).allFinite()) << step;
    }
  }
}

}  // namespace
