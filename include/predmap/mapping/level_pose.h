#pragma once
/// \file level_pose.h
/// \brief Estimating the map frame of a recorded cloud from its dominant plane (the floor
/// or a table), for recordings that carry no pose.

#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <cstddef>
#include <optional>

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

/// A pinhole camera's intrinsics, pixels: pixel (u, v) (column, row) sees the ray
/// ((u - cx) / fx, (v - cy) / fy, 1) of the camera's optical frame.
struct PinholeIntrinsics {
  float fx = 0.f, fy = 0.f, cx = 0.f, cy = 0.f;
};

/// The intrinsics of the camera in whose optical frame (z forward, x right, y down) an
/// organized cloud lies, if it lies in one: on an even sample of about 4000 of its pixels,
/// every finite point in front of the camera (z > 0) and at least 99% of them within
/// max_error pixels of their pixel's ray (x / z and y / z straight lines in the column and
/// the row, fitted by least squares), as a depth camera's driver writes its clouds (PCL's
/// OpenNI grabber, a stereo rig's: within 0.02 pixels). None for an unorganized cloud, one
/// with fewer than 100 finite points in the sample, or one in any other frame: a map frame,
/// or a camera's cloud turned by 3 degrees or moved by 10 cm misses its rays by pixels.
///
/// Why: PCL writes the identity VIEWPOINT for a cloud without a pose, whatever frame its
/// points are in; this tells a camera's own cloud, which must be levelled before it makes a
/// height map, from one already in a map frame. Throws predmap::Error for a max_error that is
/// not positive and finite.
template <typename PointT>
std::optional<PinholeIntrinsics> opticalFrameIntrinsics(const pcl::PointCloud<PointT>& cloud,
                                                        float max_error = 0.5f);

/// One level pose for the frames of a recording without poses: held while the camera stands
/// still on its floor, started over when it tilts or changes height.
///
/// Why: each frame's own floor (estimateLevelPose) differs from the last by a few tenths of
/// a degree (RANSAC's inliers change with the depth noise; a hand-held camera shakes), and
/// such a tilt moves an object 1.5 m away by about a centimetre: levelled frame by frame,
/// a static scene seems to move, and a thin object's jitter adds up to a track marked dynamic.
/// A frame whose floor plane lies within max_tilt and max_offset of the held one (both in
/// the sensor frame) joins the held plane, a running mean over the last `memory` frames;
/// any other frame starts over from its own plane (restarted()).
class LevelPoseSmoother {
public:
  struct Parameters {
    float max_tilt = 0.0175f;  ///< rad (1 degree) between a frame's floor normal and the held one
    float max_offset = 0.02f;  ///< m between their distances from the sensor
    int memory = 10;           ///< frames the running mean weighs (a frame adds 1 / min(k, memory))
  };

  LevelPoseSmoother() = default;
  explicit LevelPoseSmoother(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range.
  void setParameters(const Parameters& p);

  /// The pose for a frame whose own levelling gave `frame` (its plane is used). Throws
  /// predmap::Error, holding what it held, if the plane is not finite or has no normal.
  Eigen::Isometry3f update(const LevelPose& frame);
  /// Whether the last update started over: the first frame, or the camera moved.
  bool restarted() const { return restarted_; }
  /// Frames in the held plane since it was last started over.
  int heldFrames() const { return frames_; }
  /// The held plane, n.p + d = 0 in the sensor frame with |n| = 1.
  const Eigen::Vector4f& plane() const { return plane_; }
  void reset() { frames_ = 0, restarted_ = false, plane_.setZero(); }

private:
  Parameters params_;
  Eigen::Vector4f plane_ = Eigen::Vector4f::Zero();
  int frames_ = 0;
  bool restarted_ = false;
};

}  // namespace predmap

#ifdef PCL_NO_PRECOMPILE
#include <predmap/mapping/impl/level_pose.hpp>
#endif
