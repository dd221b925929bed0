#pragma once
/// \file level_pose.hpp
/// \brief Template bodies of estimateLevelPose<PointT> and opticalFrameIntrinsics<PointT>.
#include <predmap/common/error.h>
#include <predmap/mapping/level_pose.h>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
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

/// Least squares of a pixel coordinate's ray slope (x / z or y / z) on the coordinate.
struct RayLine {
  double n = 0, s = 0, ss = 0, t = 0, st = 0;  // count, sums of the coordinate, its square,
                                               // the slope, their product
  void add(double coord, double slope) {
    n += 1, s += coord, ss += coord * coord, t += slope, st += coord * slope;
  }
  // slope = a coord + b; a = 1 / f, b = -c / f. False when the coordinates do not spread.
  bool fit(double& a, double& b) const {
    const double var = n * ss - s * s;
    if (!(var > 0.0)) return false;
    a = (n * st - s * t) / var;
    b = (t - a * s) / n;
    return a > 0.0 && std::isfinite(a) && std::isfinite(b);
  }
};

}  // namespace detail

template <typename PointT>
std::optional<PinholeIntrinsics> opticalFrameIntrinsics(const pcl::PointCloud<PointT>& cloud,
                                                        float max_error) {
  if (!(max_error > 0.f) || !std::isfinite(max_error))
    detail::throwInvalid("opticalFrameIntrinsics", "max_error", max_error,
                         "must be positive and finite");
  constexpr std::size_t kSamplePixels = 4000, kMinPoints = 100;
  const std::size_t w = cloud.width, h = cloud.height;
  if (h < 2 || w < 2 || w * h != cloud.size()) return std::nullopt;
  const auto step = static_cast<std::size_t>(
      std::max(1.0, std::floor(std::sqrt(static_cast<double>(w * h) / kSamplePixels))));
  // Visits the sample's finite points; false as soon as one is behind the camera.
  const auto forEachSample = [&](auto&& visit) {
    for (std::size_t v = 0; v < h; v += step)
      for (std::size_t u = 0; u < w; u += step) {
        const PointT& p = cloud.points[v * w + u];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
        if (!(p.z > 0.f)) return false;
        visit(static_cast<double>(u), static_cast<double>(v), static_cast<double>(p.x) / p.z,
              static_cast<double>(p.y) / p.z);
      }
    return true;
  };
  detail::RayLine cols, rows;
  if (!forEachSample([&](double u, double v, double tx, double ty) {
        cols.add(u, tx);
        rows.add(v, ty);
      }))
    return std::nullopt;
  double ax = 0, bx = 0, ay = 0, by = 0;
  if (cols.n < kMinPoints || !cols.fit(ax, bx) || !rows.fit(ay, by)) return std::nullopt;
  std::size_t off = 0;  // points further than max_error pixels from their ray
  forEachSample([&](double u, double v, double tx, double ty) {
    off += std::abs(tx - (ax * u + bx)) > max_error * ax ||
           std::abs(ty - (ay * v + by)) > max_error * ay;
  });
  if (off * 100 > static_cast<std::size_t>(cols.n)) return std::nullopt;
  PinholeIntrinsics k;
  k.fx = static_cast<float>(1.0 / ax), k.cx = static_cast<float>(-bx / ax);
  k.fy = static_cast<float>(1.0 / ay), k.cy = static_cast<float>(-by / ay);
  return k;
}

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
                                                            float);                           \
  template std::optional<predmap::PinholeIntrinsics> predmap::opticalFrameIntrinsics<T>(      \
      const pcl::PointCloud<T>&, float);
