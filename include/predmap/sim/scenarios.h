#pragma once
/// \file scenarios.h
/// \brief Named scenes of the paper's experiments (documented in docs/scenarios.md), with
/// the camera pose, the grid window and the robot's start and goal that go with them.

#include <predmap/grid/grid_geometry.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scene.h>

#include <cstdint>
#include <string>
#include <vector>

namespace predmap {
namespace sim {

/// A scene at t = 0 (moving objects carry their Motion), observed by a camera over a local
/// grid window, with a walking task for the planner.
struct Scenario {
  std::string name;
  std::string description;
  Scene scene;
  Eigen::Isometry3f camera_pose = Eigen::Isometry3f::Identity();
  GridGeometry grid;
  Position start = Position::Zero();  ///< robot start (it faces +x)
  Position goal = Position::Zero();   ///< goal of the walk
  double duration = 10.0;             ///< seconds of interesting motion
};

/// The default humanoid head: 1.65 m above the floor at the map origin, looking along +x,
/// pitched down 45 degrees, so the floor is seen from about 0.6 m to 4.4 m ahead.
Eigen::Isometry3f defaultHeadPose();

/// The paper's run-time scene (Fig. 5 setting): 200 x 200 cells at 0.02 m, three static
/// objects (a flat box, a tall box, a cylinder) and three dynamic ones (two sliding boxes,
/// a rolling ball).
Scenario fig5Scenario();
/// Fig. 11: a ball rolls into the gap between two tall obstacles on the direct path and
/// stops there; a low bar beside the gap can be stepped over.
Scenario gapScenario();
/// Fig. 12: a ball rolls toward the robot along the direct path; a flat box beside the path
/// can be stepped onto.
Scenario oncomingScenario();
/// Boxes slide across the robot's path with friction, entering and leaving the view.
Scenario crossingScenario();
/// Two to six randomized objects and motions, from the seed.
Scenario randomScenario(std::uint32_t seed);

/// Names accepted by scenarioByName().
std::vector<std::string> scenarioNames();
/// The scenario of that name (the seed matters for "random" only); throws predmap::Error
/// naming an unknown name.
Scenario scenarioByName(const std::string& name, std::uint32_t seed = 1);

}  // namespace sim
}  // namespace predmap
