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

/// Finds the supporting plane and levels the cloud on it. Up to 4 planes are extracted one
/// after the other with PCL's RANSAC (pcl::SACSegmentation, SACMODEL_PLANE, 1000
/// iterations, on an even subsample of at most 30 000 points; points within
/// distance_threshold metres are inliers), each holding at least min_inlier_ratio of the
/// points; the largest of those below the camera's horizon (normal tilted up in the image,
/// -n.y >= 0.25 in the optical frame) wins: the floor or a table rather than a wall, even
/// when the wall is larger. Without such a plane, the largest one. Deterministic (PCL's
/// fixed seed, a fixed subsample). Throws predmap::Error when the cloud has fewer than 3
/// finite points or no plane holds min_inlier_ratio of them.
template <typename PointT>
LevelPose estimateLevelPose(const pcl::PointCloud<PointT>& cloud, float distance_threshold = 0.02f,
                            float min_inlier_ratio = 0.1f);

/// The levelling rotation and translation for a plane n.p + d = 0 in the sensor frame
/// (n toward the sensor, d > 0), as described for LevelPose::pose.
Eigen::Isometry3f levelPoseFromPlane(const Eigen::Vector4f& plane);

}  // namespace predmap

#ifdef PCL_NO_PRECOMPILE
#include <predmap/mapping/impl/level_pose.hpp>
#endif
