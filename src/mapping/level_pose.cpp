// levelPoseFromPlane, and estimateLevelPose instantiated for PCL's XYZ point types (define
// PCL_NO_PRECOMPILE to use custom point types instead).
#include <predmap/mapping/level_pose.h>
#include <predmap/mapping/impl/level_pose.hpp>

#include <pcl/point_types.h>
#include <pcl/impl/instantiate.hpp>

#include <cmath>

namespace predmap {

Eigen::Isometry3f levelPoseFromPlane(const Eigen::Vector4f& plane) {
  const Eigen::Vector3f n = plane.head<3>().normalized();
  const float d = plane[3] / plane.head<3>().norm();
  // Map x: the optical axis projected onto the plane; if the camera looks straight down,
  // its y axis (image down) stands in.
  Eigen::Vector3f x = Eigen::Vector3f::UnitZ() - n.z() * n;
  if (x.norm() < 1e-3f) x = Eigen::Vector3f::UnitY() - n.y() * n;
  x.normalize();
  const Eigen::Vector3f y = n.cross(x);
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear().row(0) = x.transpose();
  T.linear().row(1) = y.transpose();
  T.linear().row(2) = n.transpose();
  T.translation() = Eigen::Vector3f(0.f, 0.f, d);  // a plane point p has n.p = -d
  return T;
}

}  // namespace predmap

#ifndef PCL_NO_PRECOMPILE
PCL_INSTANTIATE(EstimateLevelPose, PCL_XYZ_POINT_TYPES)
#endif
