#pragma once
/// \file static_map.h
/// \brief A GlobalMap of a scenario's static part, built as a robot would: by inserting
/// clouds rendered from a few camera poses.

#include <predmap/mapping/global_map.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scene.h>

#include <vector>

namespace predmap {
namespace sim {

/// The scene without its moving objects.
Scene staticPart(const Scene& scene);

/// Renders staticPart(scene) from each camera pose and inserts the clouds into a new map
/// of the given voxel size (rays up to the camera's max range).
GlobalMap buildStaticMap(const Scene& scene, const std::vector<Eigen::Isometry3f>& camera_poses,
                         double resolution = 0.02, const DepthCamera& camera = DepthCamera());

}  // namespace sim
}  // namespace predmap
