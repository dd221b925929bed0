#include <predmap/common/error.h>
#include <predmap/mapping/level_pose.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/filter.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/sac_segmentation.h>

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

template <typename PointT>
LevelPose estimateLevelPose(const pcl::PointCloud<PointT>& cloud, float distance_threshold,
                            float min_inlier_ratio) {
  auto finite = std::make_shared<pcl::PointCloud<PointT>>();
  finite->reserve(cloud.size());
  for (const PointT& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) finite->push_back(p);
  if (finite->size() < 3)
    detail::throwInvalid("estimateLevelPose", "finite points", finite->size(), "are fewer than 3");
  pcl::SACSegmentation<PointT> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(distance_threshold);
  sac.setMaxIterations(200);
  sac.setOptimizeCoefficients(true);
  sac.setInputCloud(finite);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeffs;
  sac.segment(inliers, coeffs);
  const double ratio = static_cast<double>(inliers.indices.size()) / finite->size();
  if (coeffs.values.size() != 4 || ratio < min_inlier_ratio)
    detail::throwInvalid("estimateLevelPose", "dominant plane inlier ratio", ratio,
                         ("is below min_inlier_ratio = " + std::to_string(min_inlier_ratio)).c_str());
  Eigen::Vector4f plane(coeffs.values[0], coeffs.values[1], coeffs.values[2], coeffs.values[3]);
  if (plane[3] < 0.f) plane = -plane;  // normal toward the sensor (the origin)
  LevelPose out;
  out.plane = plane / plane.head<3>().norm();
  out.pose = levelPoseFromPlane(out.plane);
  out.inliers = inliers.indices.size();
  return out;
}

template LevelPose estimateLevelPose<pcl::PointXYZ>(const pcl::PointCloud<pcl::PointXYZ>&, float, float);
template LevelPose estimateLevelPose<pcl::PointXYZRGB>(const pcl::PointCloud<pcl::PointXYZRGB>&, float, float);
template LevelPose estimateLevelPose<pcl::PointXYZRGBA>(const pcl::PointCloud<pcl::PointXYZRGBA>&, float, float);
template LevelPose estimateLevelPose<pcl::PointXYZL>(const pcl::PointCloud<pcl::PointXYZL>&, float, float);
template LevelPose estimateLevelPose<pcl::PointXYZRGBL>(const pcl::PointCloud<pcl::PointXYZRGBL>&, float, float);

}  // namespace predmap
