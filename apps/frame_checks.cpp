#include "frame_checks.h"

#include <predmap/io/pcd_file.h>

#include <cmath>

namespace predmap_apps {

std::string missingPoseReason(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  if (predmap::hasViewpoint(cloud)) return "";
  if (predmap::hasDisplayViewpoint(cloud))
    return "the display VIEWPOINT of PCL's OpenNI grabber (origin 0, a half turn about x), "
           "which is no pose";
  return "an identity VIEWPOINT";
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
                              const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  constexpr std::size_t kRealFrame = 1000;  // fewer finite points: a sparse or test cloud
  const std::size_t known = raw.countKnown();
  if (known * 100 >= raw.size()) return "";
  const std::size_t finite = finitePoints(cloud);  // counted only for a nearly empty grid
  if (finite < kRealFrame) return "";
  return std::to_string(known) + " of the grid's " + std::to_string(raw.size()) +
         " cells known from " + std::to_string(finite) +
         " finite points: the sensor pose puts the cloud outside the grid (--origin, --rows, "
         "--cols) or its height band (--band); check the pose (--poses, --pose, --level)";
}

}  // namespace predmap_apps
