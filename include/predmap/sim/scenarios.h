#pragma once
/// \file scenarios.h
/// \brief Named scenes of the paper's experiments, with the camera pose and grid window
/// that go with them.

#include <predmap/grid/grid_geometry.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scene.h>

#include <string>
#include <vector>

namespace predmap {
namespace sim {

/// A scene with the camera pose and the local grid window used to observe it.
struct Scenario {
  std::string name;
  Scene scene;
  Eigen::Isometry3f camera_pose = Eigen::Isometry3f::Identity();
  GridGeometry grid;
};

/// The default humanoid head: 1.65 m above the floor at the map origin, looking along +x,
/// pitched down 45 degrees, so the floor is seen from about 0.6 m to 4.4 m ahead.
Eigen::Isometry3f defaultHeadPose();

/// The paper's run-time scene (its Fig. 5 setting): a 200 x 200 grid at 0.02 m in front of
/// the robot with three static boxes and three objects (two boxes, one ball) that move.
/// This is the scene at t = 0.
Scenario fig5Scenario();

/// Names accepted by scenarioByName().
std::vector<std::string> scenarioNames();
/// The scenario of that name; throws predmap::Error naming the unknown name.
Scenario scenarioByName(const std::string& name);

}  // namespace sim
}  // namespace predmap
