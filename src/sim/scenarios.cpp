#include <predmap/common/error.h>
#include <predmap/sim/scenarios.h>

#include <cmath>

namespace predmap {
namespace sim {

Eigen::Isometry3f defaultHeadPose() {
  return DepthCamera::headPose(0.f, 0.f, 1.65f, 0.f, static_cast<float>(M_PI / 4.0));
}

Scenario fig5Scenario() {
  Scenario s;
  s.name = "fig5";
  s.camera_pose = defaultHeadPose();
  // 4 m x 4 m in front of the robot, starting 0.5 m ahead of it.
  s.grid = GridGeometry(Position(0.5f, -2.f), 0.02f, 200, 200);
  auto& o = s.scene.objects;
  // Static: a flat box (can be stepped onto), a tall box, a cylinder.
  o.push_back(Primitive::box({1.6f, -0.6f, 0.05f}, {0.5f, 0.4f, 0.1f}, 0.3f));
  o.push_back(Primitive::box({3.0f, 0.9f, 0.3f}, {0.4f, 0.4f, 0.6f}, -0.2f));
  o.push_back(Primitive::cylinder({2.4f, -1.1f, 0.2f}, 0.15f, 0.4f));
  // Dynamic (their motion is the simulator's; here the pose at t = 0).
  o.push_back(Primitive::box({2.0f, 0.4f, 0.1f}, {0.3f, 0.3f, 0.2f}, 0.f));
  o.push_back(Primitive::box({3.4f, -0.3f, 0.15f}, {0.35f, 0.25f, 0.3f}, 0.5f));
  o.push_back(Primitive::sphere({2.6f, 0.1f, 0.12f}, 0.12f));
  return s;
}

std::vector<std::string> scenarioNames() { return {"fig5"}; }

Scenario scenarioByName(const std::string& name) {
  if (name == "fig5") return fig5Scenario();
  detail::throwInvalid("scenarioByName", "scenario", "'" + name + "'", "is not known");
}

}  // namespace sim
}  // namespace predmap
