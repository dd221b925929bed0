#include <predmap/sim/depth_camera.h>

#include <algorithm>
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

namespace {
// Pixel rectangle that contains an object's image (conservative: its bounding box's
// corners); the whole image when the box reaches behind the camera.
struct PixelBox {
  int u0, u1, v0, v1;
};
PixelBox pixelBox(const Primitive& p, const Eigen::Isometry3f& T_camera_map,
                  const CameraIntrinsics& k) {
  Eigen::Vector3f lo, hi;
  p.bounds(lo, hi);
  float u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f corner((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                                 (i & 4) ? hi.z() : lo.z());
    const Eigen::Vector3f c = T_camera_map * corner;
    if (c.z() < 1e-3f) return {0, k.width - 1, 0, k.height - 1};
    const float u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  auto clampTo = [](float x, int n) {
    return static_cast<int>(std::clamp(x, -1.f, static_cast<float>(n)));
  };
  return {clampTo(std::floor(u0) - 1, k.width), clampTo(std::ceil(u1) + 1, k.width),
          clampTo(std::floor(v0) - 1, k.height), clampTo(std::ceil(v1) + 1, k.height)};
}
}  // namespace

void DepthCamera::render(const Scene& scene, const Eigen::Isometry3f& T_map_camera,
                         pcl::PointCloud<pcl::PointXYZ>& cloud, std::vector<int>* hit_ids) const {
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

  // Only objects whose image rectangle holds a pixel are intersected with its ray.
  std::vector<PixelBox> boxes;
  for (const Primitive& p : scene.objects) boxes.push_back(pixelBox(p, T_map_camera.inverse(), k));
  std::vector<int> row_objects;

  for (int v = 0; v < k.height; ++v) {
    row_objects.clear();
    for (std::size_t i = 0; i < boxes.size(); ++i)
      if (v >= boxes[i].v0 && v <= boxes[i].v1) row_objects.push_back(static_cast<int>(i));
    for (int u = 0; u < k.width; ++u) {
      // Ray with unit optical-axis component, so the ray parameter is the depth.
      const Eigen::Vector3f ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.f);
      const Eigen::Vector3f d = R * ray;
      float t = std::numeric_limits<float>::max();
      int id = -1;
      if (scene.floor && d.z() < 0.f) {
        t = -o.z() / d.z();
        id = 0;
      }
      for (int i : row_objects) {
        if (u < boxes[i].u0 || u > boxes[i].u1) continue;
        const float ti = scene.objects[i].intersect(o, d, 1e-4f);
        if (ti > 0.f && ti < t) {
          t = ti;
          id = i + 1;
        }
      }
      pcl::PointXYZ& p = cloud.at(u, v);
      bool valid = id >= 0 && t >= k.min_range && t <= k.max_range;
      if (valid && noise_.dropout > 0.f && uniform(rng) < noise_.dropout) valid = false;
      if (!valid) {
        p.x = p.y = p.z = nan;
        continue;
      }
      if (noisy) t += (noise_.sigma_const + noise_.sigma_quadratic * t * t) * gauss(rng);
      if (noise_.quantization > 0.f) t = std::round(t / noise_.quantization) * noise_.quantization;
      p.getVector3fMap() = t * ray;
      if (hit_ids) (*hit_ids)[static_cast<std::size_t>(v) * k.width + u] = id;
    }
  }
}

}  // namespace sim
}  // namespace predmap
