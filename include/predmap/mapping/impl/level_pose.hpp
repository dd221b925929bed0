#pragma once
/// \file level_pose.hpp
/// \brief Template body of estimateLevelPose<PointT>.
#include <predmap/common/error.h>
#include <predmap/mapping/level_pose.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace predmap {

namespace detail {

constexpr std::size_t kMaxSamplePoints = 30000;  // RANSAC runs on an even subsample
constexpr int kMaxPlanes = 4;                    // planes extracted one after the other
constexpr int kIterations = 1000;                // per plane: finds a 10% plane with p > 0.9999
// A plane whose normal (toward the sensor) tilts up in the image by more than this much
// (-n.y in the optical frame, y pointing down) lies below the camera's horizon: the floor or
// a table, not a wall or the ceiling.
constexpr float kBelowHorizon = 0.25f;

struct PlaneCandidate {
  Eigen::Vector4f plane;  // n.p + d = 0, |n| = 1, d > 0
  std::size_t inliers;    // in the subsample
};

// Sequential RANSAC on the subsample: the largest plane, its inliers removed, the next...
template <typename PointT>
std::vector<PlaneCandidate> extractPlanes(typename pcl::PointCloud<PointT>::Ptr points,
                                          float threshold, std::size_t min_inliers) {
  std::vector<PlaneCandidate> planes;
  pcl::SACSegmentation<PointT> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(threshold);
  sac.setMaxIterations(kIterations);
  sac.setOptimizeCoefficients(true);
  for (int k = 0; k < kMaxPlanes && points->size() >= std::max<std::size_t>(3, min_inliers); ++k) {
    sac.setInputCloud(points);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coeffs;
    sac.segment(inliers, coeffs);
    if (coeffs.values.size() != 4 || inliers.indices.size() < min_inliers) break;
    Eigen::Vector4f plane(coeffs.values[0], coeffs.values[1], coeffs.values[2], coeffs.values[3]);
    plane /= plane.head<3>().norm();
    if (plane[3] < 0.f) plane = -plane;  // normal toward the sensor (the origin)
    planes.push_back({plane, inliers.indices.size()});
    std::vector<char> drop(points->size(), 0);
    for (const int i : inliers.indices) drop[static_cast<std::size_t>(i)] = 1;
    auto rest = std::make_shared<pcl::PointCloud<PointT>>();
    rest->reserve(points->size() - inliers.indices.size());
    for (std::size_t i = 0; i < points->size(); ++i)
      if (!drop[i]) rest->push_back((*points)[i]);
    points = rest;
  }
  return planes;
}

}  // namespace detail

template <typename PointT>
LevelPose estimateLevelPose(const pcl::PointCloud<PointT>& cloud, float distance_threshold,
                            float min_inlier_ratio) {
  std::size_t finite_count = 0;
  for (const PointT& p : cloud)
    finite_count += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  if (finite_count < 3)
    detail::throwInvalid("estimateLevelPose", "finite points", finite_count, "are fewer than 3");
  // An even subsample (every k-th finite point): the same cloud gives the same planes.
  const std::size_t stride =
      (finite_count + detail::kMaxSamplePoints - 1) / detail::kMaxSamplePoints;
  auto sample = std::make_shared<pcl::PointCloud<PointT>>();
  sample->reserve(finite_count / stride + 1);
  std::size_t n = 0;
  for (const PointT& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && n++ % stride == 0)
      sample->push_back(p);
  const auto min_inliers = static_cast<std::size_t>(std::ceil(min_inlier_ratio * sample->size()));
  const std::vector<detail::PlaneCandidate> planes = detail::extractPlanes<PointT>(
      sample, distance_threshold, std::max<std::size_t>(min_inliers, 3));
  // The largest plane below the camera's horizon (the floor, or a table); without one (a
  // camera looking straight down, or rolled), the largest plane.
  const detail::PlaneCandidate* best = nullptr;
  for (const detail::PlaneCandidate& c : planes)
    if (-c.plane[1] >= detail::kBelowHorizon && (!best || c.inliers > best->inliers)) best = &c;
  if (!best && !planes.empty()) best = &planes.front();
  if (!best) {
    detail::throwInvalid(
        "estimateLevelPose", "plane inlier ratio", 0.0,
        ("no plane holds min_inlier_ratio = " + std::to_string(min_inlier_ratio) + " of the points")
            .c_str());
  }
  LevelPose out;
  out.plane = best->plane;
  out.pose = levelPoseFromPlane(out.plane);
  for (const PointT& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      out.inliers += std::abs(out.plane.head<3>().dot(p.getVector3fMap()) + out.plane[3]) <=
                     distance_threshold;
  return out;
}

}  // namespace predmap

#define PCL_INSTANTIATE_EstimateLevelPose(T)                                                  \
  template predmap::LevelPose predmap::estimateLevelPose<T>(const pcl::PointCloud<T>&, float, \
                                                            float);
