#pragma once
// What the programs say about a frame that gives the map little to work with: a PCD whose
// VIEWPOINT holds no pose (the map frame is then the camera's), and a cloud whose points
// fall outside the grid or the height band (a wrong pose or grid), so that a user who gets
// an empty map is told why instead of guessing.
#include <predmap/grid/grid_layer.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

namespace predmap_apps {

/// Why the cloud's VIEWPOINT is no sensor pose, as a phrase ("an identity VIEWPOINT"), or
/// empty when it is one (predmap::hasViewpoint).
std::string missingPoseReason(const pcl::PointCloud<pcl::PointXYZ>& cloud);

/// Empty unless a frame's projection (raw: the pipeline's heights before filtering) left
/// the grid almost empty although the cloud is a real frame: fewer than 1% of the grid's
/// cells known from at least 1000 finite points. Then the warning: how many cells from how
/// many points, and what to check.
std::string gridMissedWarning(const predmap::HeightGrid& raw,
                              const pcl::PointCloud<pcl::PointXYZ>& cloud);

}  // namespace predmap_apps
