// levelPoseFromPlane, LevelPoseSmoother, and estimateLevelPose instantiated for PCL's XYZ
// point types (define PCL_NO_PRECOMPILE to use custom point types instead).
#include <predmap/common/error.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/mapping/impl/level_pose.hpp>

#include <pcl/point_types.h>
#include <pcl/impl/instantiate.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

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

void LevelPoseSmoother::setParameters(const Parameters& p) {
  if (!(p.max_tilt >= 0.f && p.max_tilt < 1.5f))
    detail::throwInvalid("LevelPoseSmoother", "max_tilt", p.max_tilt, "must be in [0, 1.5) rad");
  if (!(p.max_offset >= 0.f) || !std::isfinite(p.max_offset))
    detail::throwInvalid("LevelPoseSmoother", "max_offset", p.max_offset,
                         "must be finite and >= 0");
  if (p.memory < 1) detail::throwInvalid("LevelPoseSmoother", "memory", p.memory, "must be >= 1");
  params_ = p;
}

Eigen::Isometry3f LevelPoseSmoother::update(const LevelPose& frame) {
  const float norm = frame.plane.head<3>().norm();
  if (!frame.plane.allFinite() || !(norm > 1e-6f)) {
    std::ostringstream s;
    s << "LevelPoseSmoother::update: the frame's plane (" << frame.plane.transpose()
      << ") is not finite or has no normal";
    throw Error(s.str());
  }
  const Eigen::Vector4f plane = frame.plane / norm;
  const float cos_tilt = plane.head<3>().dot(plane_.head<3>());
  // acos is ill-conditioned near 1, so the tilt is compared through its cosine.
  restarted_ = frames_ == 0 || cos_tilt < std::cos(params_.max_tilt) ||
               std::abs(plane[3] - plane_[3]) > params_.max_offset;
  if (restarted_) {
    plane_ = plane;
    frames_ = 1;
  } else {
    ++frames_;
    const float w = 1.f / static_cast<float>(std::min(frames_, params_.memory));
    plane_ += w * (plane - plane_);
    plane_ /= plane_.head<3>().norm();
  }
  return levelPoseFromPlane(plane_);
}

}  // namespace predmap

#ifndef PCL_NO_PRECOMPILE
PCL_INSTANTIATE(EstimateLevelPose, PCL_XYZ_POINT_TYPES)
#endif
