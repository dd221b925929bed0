#pragma once
/// \file depth_camera.h
/// \brief A virtual pinhole depth camera (ASUS Xtion Pro Live defaults) that ray casts a
/// Scene into an organized cloud in the camera optical frame, with occlusion and noise.

#include <predmap/sim/scene.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace predmap {
namespace sim {

/// Pinhole intrinsics and valid depth range (depth = z in the optical frame).
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  float fx = 525.f, fy = 525.f;
  float cx = 319.5f, cy = 239.5f;
  float min_range = 0.5f;
  float max_range = 4.5f;

  /// The Xtion's 320 x 240 (QVGA) mode: the same field of view at half the resolution.
  static CameraIntrinsics qvga() {
    CameraIntrinsics k;
    k.width = 320;
    k.height = 240;
    k.fx = k.fy = 262.5f;
    k.cx = 159.5f;
    k.cy = 119.5f;
    return k;
  }
};

/// Depth noise model. sigma(z) = sigma_const + sigma_quadratic * z^2 (structured light).
struct DepthNoise {
  float sigma_const = 0.f;
  float sigma_quadratic = 0.f;
  /// Probability that a valid pixel drops out (NaN).
  float dropout = 0.f;
  /// Depth quantization step in metres (an Xtion reports millimetres); 0 = none.
  float quantization = 0.f;
  std::uint32_t seed = 1;
};

/// Renders a Scene from a camera pose. The cloud is organized (width x height), in the
/// optical frame (z forward, x right, y down); pixels that see nothing in range are NaN,
/// so shadows behind tall objects come out as a real sensor gives them.
class DepthCamera {
public:
  DepthCamera() = default;
  explicit DepthCamera(const CameraIntrinsics& intrinsics) : intrinsics_(intrinsics) {}

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  void setNoise(const DepthNoise& noise) { noise_ = noise; }

  /// The optical-frame pose of a head-mounted camera at (x, y, height) looking along the
  /// heading yaw and pitched down by pitch_down radians.
  static Eigen::Isometry3f headPose(float x, float y, float height, float yaw, float pitch_down);

  /// Ray casts the scene. hit_ids, if given, receives per pixel the Scene::intersect id
  /// (0 floor, i + 1 object i, -1 none or out of range).
  void render(const Scene& scene, const Eigen::Isometry3f& T_map_camera,
              pcl::PointCloud<pcl::PointXYZ>& cloud, std::vector<int>* hit_ids = nullptr) const;

private:
  CameraIntrinsics intrinsics_;
  DepthNoise noise_;
};

}  // namespace sim
}  // namespace predmap
