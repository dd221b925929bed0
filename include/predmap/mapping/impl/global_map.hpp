#pragma once
// Template body of GlobalMap::insertCloud for a point type.
#include <predmap/mapping/global_map.h>

#include <cmath>

namespace predmap {

template <typename PointT>
void GlobalMap::insertCloud(const pcl::PointCloud<PointT>& cloud,
                            const Eigen::Isometry3f& sensor_pose, double max_range) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const PointT& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      points.emplace_back(p.x, p.y, p.z);
  insertPoints(points, sensor_pose, max_range);
}

}  // namespace predmap
