#pragma once
/// \file height_grid_projection.hpp
/// \brief Template bodies of HeightGridProjection<PointT>.

#include <predmap/common/error.h>
#include <predmap/filters/grid_cloud.h>
#include <predmap/filters/height_grid_projection.h>

#include <algorithm>
#include <cmath>

namespace predmap {

namespace detail {
/// The pose and geometry folded into the few constants the inner loop needs: the rows of
/// the rotation, pre-scaled into cell units for x and y.
struct ProjectionParams {
  Eigen::Vector3f cx, cy, cz;  // col = cx.p + ox, row = cy.p + oy, z = cz.p + oz
  float ox, oy, oz;
  float cols, rows;
  int stride;
  float min_z, max_z;
};

/// Projects one point. Non-finite coordinates make fc or fr NaN or infinite, so the single
/// range test rejects them together with the points outside the grid or the band: no
/// separate finiteness check in the hot loop.
inline void projectPoint(const ProjectionParams& p, float* cells, float x, float y, float z) {
  const Eigen::Vector3f v(x, y, z);
  const float fc = p.cx.dot(v) + p.ox;
  const float fr = p.cy.dot(v) + p.oy;
  const float h = p.cz.dot(v) + p.oz;
  if (fc >= 0.f && fc < p.cols && fr >= 0.f && fr < p.rows && h >= p.min_z && h <= p.max_z) {
    float& cell = cells[static_cast<int>(fr) * p.stride + static_cast<int>(fc)];
    cell = std::max(cell, h);
  }
}
}  // namespace detail

template <typename PointT>
void HeightGridProjection<PointT>::setSensorPose(const Eigen::Isometry3f& pose) {
  if (!pose.matrix().allFinite())
    throw Error("HeightGridProjection::setSensorPose: pose has non-finite entries");
  pose_ = pose;
}

template <typename PointT>
void HeightGridProjection<PointT>::setHeightBand(float min_z, float max_z) {
  if (std::isnan(min_z) || std::isnan(max_z) || min_z > max_z)
    throw Error("HeightGridProjection::setHeightBand: min_z = " + std::to_string(min_z) +
                ", max_z = " + std::to_string(max_z) + " is not a valid band");
  min_z_ = min_z;
  max_z_ = max_z;
}

template <typename PointT>
void HeightGridProjection<PointT>::projectAll(float* cells,
                                              const detail::ProjectionParams& p) const {
  for (const PointT& pt : input_->points) detail::projectPoint(p, cells, pt.x, pt.y, pt.z);
}

template <typename PointT>
void HeightGridProjection<PointT>::projectIndexed(float* cells,
                                                  const detail::ProjectionParams& p) const {
  const auto& pts = input_->points;
  for (const auto i : *indices_) detail::projectPoint(p, cells, pts[i].x, pts[i].y, pts[i].z);
}

template <typename PointT>
void HeightGridProjection<PointT>::filter(HeightGrid& grid) {
  if (geometry_.size() == 0)
    throw Error("HeightGridProjection::filter: grid geometry is not set (0 x 0 cells)");
  // -inf marks "no point yet" so that the inner loop is a plain max; turned into NaN below.
  grid.reset(geometry_, -std::numeric_limits<float>::infinity());
  if (input_ && !input_->empty() && initCompute()) {
    const float inv = 1.f / geometry_.resolution();
    const Eigen::Matrix3f R = pose_.linear();
    const Eigen::Vector3f t = pose_.translation();
    detail::ProjectionParams p;
    p.cx = R.row(0).transpose() * inv;
    p.cy = R.row(1).transpose() * inv;
    p.cz = R.row(2).transpose();
    p.ox = (t.x() - geometry_.origin().x()) * inv;
    p.oy = (t.y() - geometry_.origin().y()) * inv;
    p.oz = t.z();
    p.cols = static_cast<float>(geometry_.cols());
    p.rows = static_cast<float>(geometry_.rows());
    p.stride = geometry_.cols();
    p.min_z = min_z_;
    p.max_z = max_z_;
    if (fake_indices_)
      projectAll(grid.data().data(), p);
    else
      projectIndexed(grid.data().data(), p);
    deinitCompute();
  }
  grid.data() = (grid.data() == -std::numeric_limits<float>::infinity())
                    .select(HeightGrid::kUnknown, grid.data());
}

template <typename PointT>
void HeightGridProjection<PointT>::filter(pcl::PointCloud<pcl::PointXYZ>& grid_cloud) {
  HeightGrid grid;
  filter(grid);
  toPointCloud(grid, grid_cloud);
}

}  // namespace predmap

#define PCL_INSTANTIATE_HeightGridProjection(T) \
  template class predmap::HeightGridProjection<T>;
