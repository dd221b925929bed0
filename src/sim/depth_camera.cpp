#include <predmap/sim/depth_camera.h>

#include <cmath>
#include <limits>
#include <random>

namespace predmap {
namespace sim {

Eigen::Isometry3f DepthCamera::headPose(float x, float y, float height, float yaw,
                                        float pitch_down) {
  // Optical frame: z forward (along the heading, pitched down), x right, y = z cross x.
  const float cy = std::cos(yaw), sy = std::sin(yaw);
  const float cp = std::cos(pitch_down), sp = std::sin(pitch_down);
  const Eigen::Vector3f forward(cp * cy, cp * sy, -sp);
  const Eigen::Vector3f right(sy, -cy, 0.f);
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = forward.cross(right);
  T.linear().col(2) = forward;
  T.translation() = Eigen::Vector3f(x, y, height);
  return T;
}

void DepthCamera::render(const Scene& scene, const Eigen::Isometry3f& T_map_camera,
                         pcl::PointCloud<pcl::PointXYZ>& cloud,
                         std::vector<int>* hit_ids) const {
  const CameraIntrinsics& k = intrinsics_;
  cloud.resize(static_cast<std::size_t>(k.width), static_cast<std::size_t>(k.height));
  cloud.is_dense = false;
  cloud.sensor_origin_ << T_map_camera.translation(), 0.f;
  cloud.sensor_orientation_ = Eigen::Quaternionf(T_map_camera.linear());
  if (hit_ids) hit_ids->assign(cloud.size(), -1);

  std::mt19937 rng(noise_.seed);
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  const bool noisy = noise_.sigma_const > 0.f || noise_.sigma_quadratic > 0.f;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Matrix3f R = T_map_camera.linear();
  const Eigen::Vector3f o = T_map_camera.translation();

  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      // Ray with unit optical-axis component, so the ray parameter is the depth.
      const Eigen::Vector3f ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.f);
      float t = 0.f;
      const int id = scene.intersect(o, R * ray, 1e-4f, std::numeric_limits<float>::max(), t);
      pcl::PointXYZ& p = cloud.at(u, v);
      bool valid = id >= 0 && t >= k.min_range && t <= k.max_range;
      if (valid && noise_.dropout > 0.f && uniform(rng) < noise_.dropout) valid = false;
      if (!valid) {
        p.x = p.y = p.z = nan;
        continue;
      }
      if (noisy) t += (noise_.sigma_const + noise_.sigma_quadratic * t * t) * gauss(rng);
      p.getVector3fMap() = t * ray;
      if (hit_ids) (*hit_ids)[static_cast<std::size_t>(v) * k.width + u] = id;
    }
}

}  // namespace sim
}  // namespace predmap
