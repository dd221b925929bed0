#pragma once
// Template body of Pipeline::update for a point type.
#include <predmap/common/error.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/pipeline/pipeline.h>

#include <chrono>
#include <cmath>

namespace predmap {

template <typename PointT>
struct Pipeline::Projector : Pipeline::ProjectorBase {
  HeightGridProjection<PointT> projection;
};

template <typename PointT>
PredictionMapSet::ConstPtr Pipeline::update(const typename pcl::PointCloud<PointT>::ConstPtr& cloud,
                                            const Eigen::Isometry3f& sensor_pose, double stamp) {
  const auto start = std::chrono::steady_clock::now();
  if (!cloud || cloud->empty()) throw Error("Pipeline::update: the cloud is empty");
  checkStamp(stamp);
  auto* p = dynamic_cast<Projector<PointT>*>(projector_.get());
  if (!p) {  // first cycle, or a new point type
    auto fresh = std::make_unique<Projector<PointT>>();
    fresh->projection.setGridGeometry(grid_);
    fresh->projection.setHeightBand(config_.height_band_min, config_.height_band_max);
    p = fresh.get();
    projector_ = std::move(fresh);
  }
  p->projection.setSensorPose(sensor_pose);  // throws for a non-finite pose
  p->projection.setDepthSmoothing(config_.depth_smoothing);
  // A grid that follows the sensor moves before the projection, but only once the cloud is
  // accepted: a rejected frame leaves the grid where it was.
  const Index move = config_.follow.enabled ? followMove(sensor_pose) : Index::Zero();
  const GridGeometry target = config_.grid.moved(grid_offset_ + move);  // as moveGrid puts it
  if (p->projection.getGridGeometry() != target) p->projection.setGridGeometry(target);
  p->projection.setInputCloud(cloud);
  // Into a scratch grid: a rejected cloud must leave the pipeline's state (raw_) unchanged.
  p->projection.filter(projected_);
  if (!projected_.anyKnown()) {
    bool any_finite = false;
    for (const PointT& q : *cloud)
      if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z)) {
        any_finite = true;
        break;
      }
    if (!any_finite) throw Error("Pipeline::update: the cloud has no finite point (NaN only)");
  }
  if (move != Index::Zero()) moveGrid(move);
  raw_.swap(projected_);
  collectViewEdge(*cloud, sensor_pose);
  const bool integrate = shouldIntegrate(sensor_pose);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return runFromRaw(stamp, ms, &sensor_pose, integrate);
}

template <typename PointT>
void Pipeline::collectViewEdge(const pcl::PointCloud<PointT>& cloud,
                               const Eigen::Isometry3f& pose) {
  edge_cells_.clear();
  edge_borders_.clear();
  // Whether the border swept over the scene since the last cloud: only then can it reveal
  // or hide part of a standing object.
  if (has_view_pose_) {
    const Eigen::Isometry3f delta = view_pose_.inverse() * pose;
    view_moved_ = delta.translation().norm() >= kViewMoveDistance ||
                  Eigen::AngleAxisf(delta.linear()).angle() >= kViewMoveAngle;
  }
  view_pose_ = pose;
  has_view_pose_ = true;
  const int m = config_.view_edge_pixels;
  if (!cloud.isOrganized() || m <= 0) return;
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  // A cloud whose width x height is not its size has no image to find a border in.
  if (static_cast<std::size_t>(w) * static_cast<std::size_t>(h) != cloud.size()) return;
  // Out of each border on the floor: the camera's axis toward it (x right, y down in the
  // image), flattened; zero where that axis stands upright.
  const auto flat = [](const Eigen::Vector3f& a) -> Eigen::Vector2f {
    const Eigen::Vector2f f = a.head<2>();
    return f.norm() > 1e-3f ? Eigen::Vector2f(f.normalized()) : Eigen::Vector2f::Zero();
  };
  const Eigen::Vector3f x_cam = pose.linear().col(0), y_cam = pose.linear().col(1);
  border_out_[kTop] = flat(-y_cam);
  border_out_[kBottom] = flat(y_cam);
  border_out_[kLeft] = flat(-x_cam);
  border_out_[kRight] = flat(x_cam);
  const auto mark = [&](int u, int v, int border) {
    const PointT& p = cloud(u, v);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return;
    const Eigen::Vector3f q = pose * p.getVector3fMap();
    Index i;
    if (q.z() >= config_.height_band_min && q.z() <= config_.height_band_max &&
        grid_.index(q.head<2>(), i)) {
      edge_cells_.push_back(static_cast<std::uint32_t>(grid_.offset(i)));
      edge_borders_.push_back(static_cast<std::uint8_t>(1u << border));
    }
  };
  for (int v = 0; v < std::min(m, h); ++v)  // the top and bottom rows: all of them
    for (int u = 0; u < w; ++u) mark(u, v, kTop), mark(u, h - 1 - v, kBottom);
  // The side columns every few rows: each pixel there is a cache miss of its own (0.1 ms a
  // VGA frame for all of them), and an object the side cuts spans many rows (a 0.12 m ball
  // at 4.5 m: 14 VGA rows).
  const int step = std::max(1, h / 120);
  for (int v = m; v < h - m; v += step) {
    for (int u = 0; u < std::min(m, w); ++u) mark(u, v, kLeft);
    for (int u = std::max(m, w - m); u < w; ++u) mark(u, v, kRight);
  }
}

}  // namespace predmap
