#include "frame_checks.h"

#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace predmap_apps {

std::string missingPoseReason(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  if (predmap::hasViewpoint(cloud)) return "";
  if (predmap::hasDisplayViewpoint(cloud))
    return "the display VIEWPOINT of PCL's OpenNI grabber (origin 0, a half turn about x), "
           "which is no pose";
  return "an identity VIEWPOINT";
}

namespace {
std::string pixels(float v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << v;
  return s.str();
}
}  // namespace

Eigen::Isometry3f ViewpointPoses::pose(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                       const std::filesystem::path& file) {
  last_in_map_frame_ = false;
  if (predmap::hasViewpoint(cloud)) {
    last_levelled_ = false;
    return predmap::viewpointPose(cloud);
  }
  const bool display = predmap::hasDisplayViewpoint(cloud);
  // An identity VIEWPOINT is what PCL writes for any cloud without a pose: a camera's own
  // cloud (its points on its pixels' rays) is levelled, any other taken as in the map frame.
  const std::optional<predmap::PinholeIntrinsics> camera =
      display ? std::nullopt : predmap::opticalFrameIntrinsics(cloud);
  if (!std::exchange(warned_, true)) {
    std::cerr << prefix_ << "warning: " << file.string() << " has " << missingPoseReason(cloud);
    if (display)
      std::cerr << ": every such frame is levelled on its floor (its dominant plane)\n";
    else if (camera)
      std::cerr << ", and its points lie on the rays of a camera's pixels (fx "
                << pixels(camera->fx) << ", fy " << pixels(camera->fy) << ", cx "
                << pixels(camera->cx) << ", cy " << pixels(camera->cy)
                << "): it is in the camera's optical frame, so every such frame is levelled on "
                   "its floor (its dominant plane)\n";
    else
      std::cerr << ": the cloud is taken as in the map frame already (z up); for one in a "
                   "camera's frame, pass "
                << identity_hint_ << "\n";
  }
  if (display || camera) return levelled(cloud, file);
  last_levelled_ = false;
  last_in_map_frame_ = true;
  return predmap::viewpointPose(cloud);
}

Eigen::Isometry3f ViewpointPoses::levelled(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                           const std::filesystem::path& file) {
  last_levelled_ = true;
  const bool held = level_.heldFrames() > 0;
  Eigen::Isometry3f pose = level_.update(predmap::estimateLevelPose(cloud));
  if (level_.restarted() && held)
    std::cerr << prefix_ << file.filename().string()
              << ": the camera moved against the floor: levelled anew on this frame\n";
  return pose;
}

namespace {
std::size_t finitePoints(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  std::size_t n = 0;
  for (const auto& p : cloud.points)
    n += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  return n;
}
}  // namespace

std::string gridMissedWarning(const predmap::HeightGrid& raw,
                              const pcl::PointCloud<pcl::PointXYZ>& cloud,
                              const std::string& pose_options) {
  constexpr std::size_t kRealFrame = 1000;  // fewer finite points: a sparse or test cloud
  const std::size_t known = raw.countKnown();
  if (known * 100 >= raw.size()) return "";
  const std::size_t finite = finitePoints(cloud);  // counted only for a nearly empty grid
  if (finite < kRealFrame) return "";
  return std::to_string(known) + " of the grid's " + std::to_string(raw.size()) +
         " cells known from " + std::to_string(finite) +
         " finite points: the sensor pose puts the cloud outside the grid (--origin, --rows, "
         "--cols) or its height band (--band); check the pose (" +
         pose_options + ")";
}

predmap::Index nearEdgeMove(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                            const Eigen::Isometry3f& pose, const predmap::GridGeometry& grid,
                            float band_min, float band_max) {
  const float y0 = grid.origin().y(), y1 = y0 + grid.length().y();
  std::vector<float> x;  // the map x of the points in the grid's rows and the band
  for (const auto& p : cloud.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3f q = pose * p.getVector3fMap();
    if (q.y() >= y0 && q.y() < y1 && q.z() >= band_min && q.z() <= band_max) x.push_back(q.x());
  }
  if (x.empty()) return predmap::Index::Zero();
  const auto nearest = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 100);
  std::nth_element(x.begin(), nearest, x.end());
  const float ahead = (grid.origin().x() - *nearest) / grid.resolution();  // cells
  if (!(ahead > 0.f)) return predmap::Index::Zero();
  return predmap::Index(0, -static_cast<int>(std::ceil(ahead)));
}

void FirstFrameGrid::place(predmap::Pipeline& pipeline, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                           const Eigen::Isometry3f& pose, bool levelled) {
  if (std::exchange(done_, true) || !levelled) return;
  const predmap::PipelineConfig& c = pipeline.config();
  const predmap::Index move =
      nearEdgeMove(cloud, pose, pipeline.grid(), c.height_band_min, c.height_band_max);
  if (move == predmap::Index::Zero()) return;
  pipeline.moveGrid(move);
  std::cerr << prefix_ << "the grid starts at x = " << pipeline.grid().origin().x()
            << " m, where the first levelled frame's nearest points are (--origin places it)\n";
}

}  // namespace predmap_apps
