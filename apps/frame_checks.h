#pragma once
// What the programs make of a frame's pose and coverage: the sensor pose from a PCD's
// VIEWPOINT (levelled where it holds none but the OpenNI grabber's display orientation), and
// what they say about a frame that gives the map little to work with (a VIEWPOINT that is
// no pose, a cloud whose points fall outside the grid or the height band), so that a user
// who gets an empty map is told why instead of guessing.
#include <predmap/grid/grid_layer.h>
#include <predmap/mapping/level_pose.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <utility>

namespace predmap_apps {

/// Why the cloud's VIEWPOINT is no sensor pose, as a phrase ("an identity VIEWPOINT"), or
/// empty when it is one (predmap::hasViewpoint).
std::string missingPoseReason(const pcl::PointCloud<pcl::PointXYZ>& cloud);

/// The sensor poses of a recording's frames as the programs take them by default: a
/// VIEWPOINT that holds a pose as it is; the OpenNI grabber's display VIEWPOINT levelled on
/// the floor (its cloud is in the camera's optical frame: a height map seen from the
/// camera's side would be of no use); an identity VIEWPOINT as it is (its cloud may be in a
/// map frame already). A VIEWPOINT that is no pose is said once, on stderr.
class ViewpointPoses {
public:
  /// prefix: what starts each message ("predmap_plan: "); identity_hint: the options that
  /// give a pose, for the identity VIEWPOINT's warning.
  ViewpointPoses(std::string prefix, std::string identity_hint)
      : prefix_(std::move(prefix)), identity_hint_(std::move(identity_hint)) {}

  /// Throws predmap::Error where a display VIEWPOINT's cloud has no floor to level on.
  Eigen::Isometry3f pose(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                         const std::filesystem::path& file);
  /// The cloud levelled on its floor, one pose held while the camera stands still on it
  /// (predmap::LevelPoseSmoother); a camera that moved against the floor is said. Throws
  /// predmap::Error where there is no floor.
  Eigen::Isometry3f levelled(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                             const std::filesystem::path& file);

private:
  std::string prefix_, identity_hint_;
  predmap::LevelPoseSmoother level_;
  bool warned_ = false;
};

/// Empty unless a frame's projection (raw: the pipeline's heights before filtering) left
/// the grid almost empty although the cloud is a real frame: fewer than 1% of the grid's
/// cells known from at least 1000 finite points. Then the warning: how many cells from how
/// many points, and what to check (pose_options: the options that give the pose).
std::string gridMissedWarning(const predmap::HeightGrid& raw,
                              const pcl::PointCloud<pcl::PointXYZ>& cloud,
                              const std::string& pose_options);

}  // namespace predmap_apps
