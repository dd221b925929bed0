#include <predmap/common/error.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace predmap {
namespace sim {

namespace {
using V2 = Eigen::Vector2f;
using V3 = Eigen::Vector3f;

// The common frame of every preset: the default head camera at the origin and a
// 200 x 200 window at 0.02 m covering x in [0.5, 4.5), y in [-2, 2).
Scenario base(const std::string& name, const std::string& description) {
  Scenario s;
  s.name = name;
  s.description = description;
  s.camera_pose = defaultHeadPose();
  s.grid = GridGeometry(Position(0.5f, -2.f), 0.02f, 200, 200);
  s.start = Position(0.f, 0.f);
  s.goal = Position(4.f, 0.f);
  return s;
}

Primitive moving(Primitive p, const Motion& m) {
  p.motion = m;
  return p;
}
}  // namespace

Eigen::Isometry3f defaultHeadPose() {
  return DepthCamera::headPose(0.f, 0.f, 1.65f, 0.f, static_cast<float>(M_PI / 4.0));
}

Scenario fig5Scenario() {
  Scenario s = base("fig5", "the paper's run-time scene: 3 static and 3 dynamic objects");
  auto& o = s.scene.objects;
  o.push_back(Primitive::box({1.6f, -0.6f, 0.05f}, {0.5f, 0.4f, 0.1f}, 0.3f));
  o.push_back(Primitive::box({3.0f, 0.9f, 0.3f}, {0.4f, 0.4f, 0.6f}, -0.2f));
  o.push_back(Primitive::cylinder({2.4f, -1.1f, 0.2f}, 0.15f, 0.4f));
  o.push_back(moving(Primitive::box({2.0f, 0.4f, 0.1f}, {0.3f, 0.3f, 0.2f}),
                     Motion::sliding({0.f, -1.2f}, 0.3f)));
  o.push_back(moving(Primitive::box({3.6f, -0.6f, 0.15f}, {0.35f, 0.25f, 0.3f}, 0.5f),
                     Motion::sliding({-0.9f, 0.9f}, 0.25f)));
  o.push_back(moving(Primitive::sphere({3.9f, 0.2f, 0.12f}, 0.12f),
                     Motion::rolling({-0.5f, 0.1f}, 0.003f)));
  s.duration = 6.0;
  return s;
}

Scenario gapScenario() {
  Scenario s = base("gap", "a ball rolls into the gap between two obstacles on the direct path");
  auto& o = s.scene.objects;
  // A row of obstacles across the path at x = 2.2: tall blocks leave a 0.5 m gap at y = 0;
  // beside it, at y = 0.55..1.25, a low bar (0.05 m high, 0.04 m deep, like a cable
  // guard) can be stepped over: a 0.3 m step with 0.21 m feet clears 0.09 m between them.
  o.push_back(Primitive::box({2.2f, -1.0f, 0.3f}, {0.3f, 1.5f, 0.6f}));
  o.push_back(Primitive::box({2.2f, 0.4f, 0.3f}, {0.3f, 0.3f, 0.6f}));
  o.push_back(Primitive::box({2.2f, 0.9f, 0.025f}, {0.04f, 0.7f, 0.05f}));
  o.push_back(Primitive::box({2.2f, 1.6f, 0.3f}, {0.3f, 0.7f, 0.6f}));
  // The ball rolls from the far side toward the gap and stops in it: rolling resistance
  // 0.0085 stops a 0.5 m/s ball after 1.5 m (v^2 / (2 c g)).
  o.push_back(moving(Primitive::sphere({3.7f, 0.0f, 0.15f}, 0.15f),
                     Motion::rolling({-0.5f, 0.f}, 0.0085f)));
  s.duration = 6.5;  // it comes to rest after 6 s
  return s;
}

Scenario oncomingScenario() {
  Scenario s = base("oncoming", "a ball rolls toward the robot; a flat box beside the path");
  auto& o = s.scene.objects;
  o.push_back(Primitive::box({1.8f, 0.45f, 0.05f}, {0.7f, 0.5f, 0.1f}));
  o.push_back(
      moving(Primitive::sphere({4.2f, 0.0f, 0.15f}, 0.15f), Motion::rolling({-0.6f, 0.f}, 0.002f)));
  s.duration = 6.0;
  return s;
}

Scenario crossingScenario() {
  Scenario s = base("crossing", "boxes slide across the path, entering and leaving the view");
  auto& o = s.scene.objects;
  // Enters from the right and stops in view (3.1 m at mu = 0.08).
  o.push_back(moving(Primitive::box({1.6f, -2.3f, 0.1f}, {0.3f, 0.3f, 0.2f}),
                     Motion::sliding({0.f, 2.2f}, 0.08f)));
  // Crosses the whole view and leaves it on the right.
  o.push_back(moving(Primitive::box({2.5f, 2.4f, 0.12f}, {0.35f, 0.3f, 0.24f}, 0.4f),
                     Motion::sliding({0.f, -2.5f}, 0.05f)));
  // Enters and stops near the right edge (0.8 m at mu = 0.25).
  o.push_back(moving(Primitive::box({3.3f, -2.4f, 0.1f}, {0.3f, 0.4f, 0.2f}, -0.3f),
                     Motion::sliding({0.2f, 2.0f}, 0.25f)));
  s.duration = 5.0;
  return s;
}

Scenario walkScenario() {
  Scenario s = base("walk", "a 6 m walk down a hall past boxes; a box slides across, a ball rolls");
  auto& o = s.scene.objects;
  o.push_back(Primitive::box({1.8f, -1.2f, 0.15f}, {0.4f, 0.4f, 0.3f}));
  o.push_back(Primitive::box({3.2f, 1.3f, 0.2f}, {0.5f, 0.4f, 0.4f}, 0.3f));
  o.push_back(Primitive::box({5.4f, -1.1f, 0.1f}, {0.6f, 0.4f, 0.2f}, -0.2f));
  o.push_back(Primitive::cylinder({5.3f, 1.5f, 0.25f}, 0.15f, 0.5f));
  o.push_back(Primitive::box({6.0f, 1.0f, 0.3f}, {0.4f, 0.4f, 0.6f}));
  o.push_back(Primitive::box({7.4f, -1.3f, 0.15f}, {0.5f, 0.5f, 0.3f}, 0.4f));
  o.push_back(Primitive::box({8.6f, 0.9f, 0.1f}, {0.4f, 0.4f, 0.2f}));
  // Slides in from the right at 2 m/s and stops 0.36 m right of the path (mu 0.1: 2.04 m).
  o.push_back(moving(Primitive::box({4.5f, -2.4f, 0.1f}, {0.3f, 0.3f, 0.2f}),
                     Motion::sliding({0.f, 2.f}, 0.1f)));
  // Rolls toward the robot from 9 m and stops near 6.3 m (0.4 m/s, resistance 0.003).
  o.push_back(
      moving(Primitive::sphere({9.0f, 0.3f, 0.12f}, 0.12f), Motion::rolling({-0.4f, 0.f}, 0.003f)));
  s.goal = Position(6.f, 0.f);
  s.duration = 12.0;
  s.camera_velocity = Eigen::Vector2f(0.5f, 0.f);
  return s;
}

Eigen::Isometry3f Scenario::cameraPoseAt(double t) const {
  const float walked = static_cast<float>(std::clamp(t, 0.0, duration));
  Eigen::Isometry3f pose = camera_pose;
  pose.translation().head<2>() += walked * camera_velocity;
  return pose;
}

Scene surveyScene(const Scenario& sc) {
  Scene scene = sc.scene;
  scene.objects.erase(
      std::remove_if(scene.objects.begin(), scene.objects.end(),
                     [](const Primitive& p) { return p.motion.type != Motion::Type::Static; }),
      scene.objects.end());
  return scene;
}

Eigen::Isometry3f surveyPoseAt(const Scenario& sc, double turn) {
  const GridGeometry& g = sc.grid;
  const Eigen::Vector2f half(0.5f * g.cols() * g.resolution(), 0.5f * g.rows() * g.resolution());
  const Eigen::Vector2f centre = g.origin() + half;
  const Eigen::Isometry3f start = sc.cameraPoseAt(0.0);
  const Eigen::AngleAxisf spin(static_cast<float>(2.0 * M_PI * turn), Eigen::Vector3f::UnitZ());
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.linear() = spin.toRotationMatrix() * start.linear();
  const Eigen::Vector3f about(centre.x(), centre.y(), 0.f);
  pose.translation() = about + spin * (start.translation() - about);
  return pose;
}

namespace {
// Radius of a primitive's footprint (its bounding circle on the floor).
float footprintRadius(const Primitive& p) {
  if (p.shape == Primitive::Shape::Sphere || p.shape == Primitive::Shape::Cylinder)
    return p.size.x();
  return 0.5f * std::hypot(p.size.x(), p.size.y());
}

// Whether the candidate keeps at least `margin` between its footprint and every other
// object's at every 0.1 s of the scenario (objects do not collide in the simulator, so
// the scene must not ask them to).
bool keepsClear(const Scene& scene, const Primitive& candidate, double duration, float margin) {
  Scene s = scene;
  s.objects.push_back(candidate);
  const Simulation sim(s);
  const std::size_t c = s.objects.size() - 1;
  const auto path = sim.trajectory(c, 0.0, duration, 0.1);
  for (std::size_t i = 0; i < c; ++i) {
    const auto other = sim.trajectory(i, 0.0, duration, 0.1);
    const float clear = footprintRadius(candidate) + footprintRadius(s.objects[i]) + margin;
    for (std::size_t k = 0; k < path.size(); ++k)
      if ((path[k].position.head<2>() - other[k].position.head<2>()).norm() < clear) return false;
  }
  return true;
}
}  // namespace

Scenario randomScenario(std::uint32_t seed) {
  Scenario s = base("random", "randomized objects and motions from a seed");
  s.duration = 6.0;
  std::mt19937 rng(seed);
  auto u = [&](float a, float b) { return std::uniform_real_distribution<float>(a, b)(rng); };
  const int n = std::uniform_int_distribution<int>(2, 6)(rng);
  // Rejection sampling: a candidate whose path would meet another object's is drawn again
  // (at most 50 times per object).
  for (int i = 0; i < n; ++i)
    for (int attempt = 0; attempt < 50; ++attempt) {
      const V2 xy(u(1.0f, 4.2f), u(-1.7f, 1.7f));
      const int kind = std::uniform_int_distribution<int>(0, 3)(rng);
      const float heading = u(0.f, 2.f * static_cast<float>(M_PI));
      const V2 dir(std::cos(heading), std::sin(heading));
      Primitive p;
      if (kind == 0) {  // static box or step
        const V3 size(u(0.2f, 0.6f), u(0.2f, 0.6f), u(0.05f, 0.5f));
        p = Primitive::box({xy.x(), xy.y(), 0.5f * size.z()}, size, u(-1.5f, 1.5f));
      } else if (kind == 1) {  // sliding box
        const V3 size(u(0.2f, 0.4f), u(0.2f, 0.4f), u(0.1f, 0.35f));
        p = moving(Primitive::box({xy.x(), xy.y(), 0.5f * size.z()}, size, u(-1.5f, 1.5f)),
                   Motion::sliding(u(0.5f, 2.f) * dir, u(0.2f, 0.6f)));
      } else if (kind == 2) {  // rolling ball
        const float r = u(0.08f, 0.2f);
        p = moving(Primitive::sphere({xy.x(), xy.y(), r}, r),
                   Motion::rolling(u(0.3f, 1.f) * dir, u(0.005f, 0.02f)));
      } else {  // static cylinder
        const float h = u(0.1f, 0.6f);
        p = Primitive::cylinder({xy.x(), xy.y(), 0.5f * h}, u(0.08f, 0.2f), h);
      }
      if (keepsClear(s.scene, p, s.duration, 0.1f)) {
        s.scene.objects.push_back(p);
        break;
      }
    }
  return s;
}

std::vector<std::string> scenarioNames() {
  return {"fig5", "gap", "oncoming", "crossing", "walk", "random"};
}

Scenario scenarioByName(const std::string& name, std::uint32_t seed) {
  if (name == "fig5") return fig5Scenario();
  if (name == "gap") return gapScenario();
  if (name == "oncoming") return oncomingScenario();
  if (name == "crossing") return crossingScenario();
  if (name == "walk") return walkScenario();
  if (name == "random") return randomScenario(seed);
  detail::throwInvalid("scenarioByName", "scenario", "'" + name + "'",
                       "is not known (fig5, gap, oncoming, crossing, walk, random)");
}

}  // namespace sim
}  // namespace predmap
