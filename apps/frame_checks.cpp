#include "frame_checks.h"

#include <predmap/io/pcd_file.h>

#include <cmath>
#include <iostream>
#include <utility>

namespace predmap_apps {

std::string missingPoseReason(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  if (predmap::hasViewpoint(cloud)) return "";
  if (predmap::hasDisplayViewpoint(cloud))
    return "the display VIEWPOINT of PCL's OpenNI grabber (origin 0, a half turn about x), "
           "which is no pose";
  return "an identity VIEWPOINT";
}

Eigen::Isometry3f ViewpointPoses::pose(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                       const std::filesystem::path& file) {
  if (predmap::hasViewpoint(cloud)) return predmap::viewpointPose(cloud);
  const bool display = predmap::hasDisplayViewpoint(cloud);
  if (!std::exchange(warned_, true))
    std::cerr << prefix_ << "warning: " << file.string() << " has " << missingPoseReason(cloud)
              << (display ? ": every such frame is levelled on its floor (its dominant plane)\n"
                          : ": the cloud is taken as in the map frame already (z up); for one "
                            "in the camera's frame (as a camera's organized cloud usually is), "
                            "pass " +
                                identity_hint_ + "\n");
  return display ? levelled(cloud, file) : predmap::viewpointPose(cloud);
}

Eigen::Isometry3f ViewpointPoses::levelled(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                           const std::filesystem::path& file) {
  const bool held = level_.heldFrames() > 0;
  Eigen::Isometry3f pose = level_.update(predmap::estimateLevelPose(cloud));
  if (level_.restarted() && held)
    std::cerr << prefix_ << file.filename().string()
              << ": the camera moved against the floor: levelled anew on this frame\n";
  return pose;
}

namespace {
std::size_t finitePoints(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  std::size_t n = 0;
  for (const auto& p : cloud.points)
    n += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  return n;
}
}  // namespace

std::string gridMissedWarning(const predmap::HeightGrid& raw,
                              const pcl::PointCloud<pcl::PointXYZ>& cloud,
                              const std::string& pose_options) {
  constexpr std::size_t kRealFrame = 1000;  // fewer finite points: a sparse or test cloud
  const std::size_t known = raw.countKnown();
  if (known * 100 >= raw.size()) return "";
  const std::size_t finite = finitePoints(cloud);  // counted only for a nearly empty grid
  if (finite < kRealFrame) return "";
  return std::to_string(known) + " of the grid's " + std::to_string(raw.size()) +
         " cells known from " + std::to_string(finite) +
         " finite points: the sensor pose puts the cloud outside the grid (--origin, --rows, "
         "--cols) or its height band (--band); check the pose (" +
         pose_options + ")";
}

}  // namespace predmap_apps
