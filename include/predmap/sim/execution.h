#pragma once
/// \file execution.h
/// \brief Plays a footstep plan against the simulator's true scene: the ground truth for
/// the planners' collision rates.
#include <predmap/common/robot_model.h>
#include <predmap/planning/footstep.h>
#include <predmap/sim/scene.h>

#include <string>
#include <vector>

namespace predmap {
namespace sim {

struct ExecutionResult {
  bool collided = false;
  int step = -1;      ///< index into the footsteps of the first collision
  double time = 0.0;  ///< when it happened
  std::string what;   ///< "foothold on <object>" or "swing through <object>"
};

/// Plays the footsteps (the two start feet first, as FootstepPlanner returns them, or a
/// ReplanningPlanner's walk, which need not alternate feet nor keep a steady rate) at
/// their times in the scene's simulation. A collision is a foothold whose rectangle meets
/// a moving object from its landing until the foot lifts again (its next placement's time
/// less a step duration; the last placement of a foot: until the other foot has swung),
/// every 0.05 s, or a
/// static object whose top is not within 3 cm of the foot's height; or a swing (the foot moving on
/// a straight line from its previous placement during the step duration before landing, sampled
/// every 0.05 s and 2 cm) that meets a moving object, or a static one taller than the clearance
/// (max_step_height above the higher placement). An object at rest at that time (a box that has
/// slid to a stop) counts as static.
ExecutionResult executePlan(const Scene& scene, const std::vector<Footstep>& footsteps,
                            const RobotModel& robot = RobotModel());

/// Whether p lies in the primitive's footprint on the floor (ramps count as floor).
bool footprintContains(const Primitive& object, const Eigen::Vector2f& p);

}  // namespace sim
}  // namespace predmap
