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
  /// The camera walks with the robot at this velocity on the floor (m/s) for `duration`
  /// seconds, then stands; zero (every preset but walk): it stands at camera_pose.
  Eigen::Vector2f camera_velocity = Eigen::Vector2f::Zero();
  /// The camera's pose at t: camera_pose moved by camera_velocity * clamp(t, 0, duration).
  Eigen::Isometry3f cameraPoseAt(double t) const;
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
/// A walk of 6 m down a hall (the grid must follow the robot, PipelineConfig::follow):
/// static boxes and a cylinder on both sides up to 8.6 m ahead, a box that slides across the
/// path and stops beside it, a ball that rolls toward the robot. The head camera walks
/// along +x at 0.5 m/s for 12 s (cameraPoseAt); start (0, 0), goal (6, 0).
Scenario walkScenario();
/// Two to six randomized objects and motions, from the seed.
Scenario randomScenario(std::uint32_t seed);

/// A survey of the scenario's static scene, for building the global map before a run (the
/// paper's prior map of the static environment): the scene with its static objects only
/// (surveyScene) seen from a camera that walks once around the grid's centre over the
/// survey (surveyPoseAt: turn 0 is the scenario's camera pose at t = 0, turn 1 the same pose
/// again; every pose is that one turned about the vertical axis through the grid's centre,
/// so it keeps its height, pitch and distance and looks at the centre from every side).
Scene surveyScene(const Scenario& sc);
Eigen::Isometry3f surveyPoseAt(const Scenario& sc, double turn);

/// Names accepted by scenarioByName().
std::vector<std::string> scenarioNames();
/// The scenario of that name (the seed matters for "random" only); throws predmap::Error
/// naming an unknown name.
Scenario scenarioByName(const std::string& name, std::uint32_t seed = 1);

}  // namespace sim
}  // namespace predmap
