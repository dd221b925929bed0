#pragma once
/// \file level_pose.h
/// \brief Estimating the map frame of a recorded cloud from its dominant plane (the floor
/// or a table), for recordings that carry no pose.

#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <cstddef>

namespace predmap {

/// The result of levelling a cloud on its dominant plane.
struct LevelPose {
  /// Sensor pose in the levelled map frame: z up, the plane at z = 0, the sensor above the
  /// map origin, map +x along the sensor's optical axis (z) projected onto the plane.
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  /// The plane in the sensor frame, n.p + d = 0, n pointing toward the sensor (d > 0).
  Eigen::Vector4f plane = Eigen::Vector4f::Zero();
  std::size_t inliers = 0;
};

/// Finds the dominant plane with PCL's RANSAC (pcl::SACSegmentation, SACMODEL_PLANE;
/// points within distance_threshold metres are inliers) and levels the cloud on it.
/// Throws predmap::Error when the cloud has fewer than 3 finite points or no plane holds
/// at least min_inlier_ratio of them.
template <typename PointT>
LevelPose estimateLevelPose(const pcl::PointCloud<PointT>& cloud, float distance_threshold = 0.02f,
                            float min_inlier_ratio = 0.1f);

/// The levelling rotation and translation for a plane n.p + d = 0 in the sensor frame
/// (n toward the sensor, d > 0), as described for LevelPose::pose.
Eigen::Isometry3f levelPoseFromPlane(const Eigen::Vector4f& plane);

}  // namespace predmap
