#pragma once
/// \file height_grid_projection.hpp
/// \brief Template bodies of HeightGridProjection<PointT>.

#include <predmap/common/error.h>
#include <predmap/common/simd.h>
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

/// Points are projected in chunks of this many, so the scratch arrays stay in L1.
constexpr int kProjectionChunk = 256;

/// Pass 1 over a chunk: the cell offset (or -1) and map height of every point. Branchless
/// over plain arrays so that it vectorizes. Non-finite coordinates make fc or fr NaN or
/// infinite, so the single range test rejects them together with the points outside the
/// grid or the band: no separate finiteness check.
template <typename PointT>
PREDMAP_SIMD_CLONES void projectChunk(const ProjectionParams& p, const PointT* __restrict pts,
                                      int n, int* __restrict cell, float* __restrict height) {
  // Locals, so the compiler need not reload the parameters after each store.
  const float cx0 = p.cx[0], cx1 = p.cx[1], cx2 = p.cx[2], ox = p.ox;
  const float cy0 = p.cy[0], cy1 = p.cy[1], cy2 = p.cy[2], oy = p.oy;
  const float cz0 = p.cz[0], cz1 = p.cz[1], cz2 = p.cz[2], oz = p.oz;
  const float cols = p.cols, rows = p.rows, min_z = p.min_z, max_z = p.max_z;
  const int stride = p.stride;
  for (int i = 0; i < n; ++i) {
    const float x = pts[i].x, y = pts[i].y, z = pts[i].z;
    const float fc = cx0 * x + cx1 * y + cx2 * z + ox;
    const float fr = cy0 * x + cy1 * y + cy2 * z + oy;
    const float h = cz0 * x + cz1 * y + cz2 * z + oz;
    // Bitwise &, not &&: no branches, so the loop vectorizes.
    const bool inside =
        (fc >= 0.f) & (fc < cols) & (fr >= 0.f) & (fr < rows) & (h >= min_z) & (h <= max_z);
    // Select before converting so that rejected NaN/huge values never overflow the int.
    const int c = static_cast<int>(inside ? fc : 0.f);
    const int r = static_cast<int>(inside ? fr : 0.f);
    cell[i] = inside ? r * stride + c : -1;
    height[i] = h;
  }
}

/// Pass 2 over a chunk: the per-cell maximum. Neighbouring pixels of a depth image mostly
/// share a cell, and each update waits on the previous store to that cell; walking four
/// quarters of the chunk in lockstep gives the CPU four independent chains to overlap.
inline void scatterMax(float* cells, const int* cell, const float* height, int n) {
  const int q = n / 4;
  for (int i = 0; i < q; ++i)
    for (int k = 0; k < 4; ++k) {
      const int j = i + k * q;
      if (cell[j] >= 0) cells[cell[j]] = std::max(cells[cell[j]], height[j]);
    }
  for (int j = 4 * q; j < n; ++j)
    if (cell[j] >= 0) cells[cell[j]] = std::max(cells[cell[j]], height[j]);
}
/// Asks for the cache lines of a chunk of points (up to the cloud's end: the caller passes
/// a chunk that starts inside it; a prefetch past the end is harmless, it never faults).
template <typename PointT>
inline void prefetchChunk(const PointT* first) {
  const char* bytes = reinterpret_cast<const char*>(first);
  for (std::size_t o = 0; o < kProjectionChunk * sizeof(PointT); o += 64)
    __builtin_prefetch(bytes + o);
}
/// Turns the cells still at -inf (no point fell in them) into HeightGrid::kUnknown
/// (height_grid_projection.cpp: one vectorized pass, not a template).
void unknownWhereEmpty(float* cells, std::size_t n);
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
  alignas(64) int cell[detail::kProjectionChunk];
  alignas(64) float height[detail::kProjectionChunk];
  const PointT* pts = input_->points.data();
  const int n = static_cast<int>(input_->size());
  for (int start = 0; start < n; start += detail::kProjectionChunk) {
    const int m = std::min(detail::kProjectionChunk, n - start);
    // The next chunk's points are fetched while this one is projected: a new frame's cloud
    // is not in cache, and with the hardware prefetcher alone a VGA cloud took 0.40 ms
    // against 0.28 with this (0.28 either way from a cloud in cache).
    if (start + detail::kProjectionChunk < n)
      detail::prefetchChunk(pts + start + detail::kProjectionChunk);
    detail::projectChunk(p, pts + start, m, cell, height);
    detail::scatterMax(cells, cell, height, m);
  }
}

template <typename PointT>
void HeightGridProjection<PointT>::projectIndexed(float* cells,
                                                  const detail::ProjectionParams& p) const {
  alignas(64) PointT gathered[detail::kProjectionChunk];
  alignas(64) int cell[detail::kProjectionChunk];
  alignas(64) float height[detail::kProjectionChunk];
  const auto& pts = input_->points;
  const auto& idx = *indices_;
  const int n = static_cast<int>(idx.size());
  for (int start = 0; start < n; start += detail::kProjectionChunk) {
    const int m = std::min(detail::kProjectionChunk, n - start);
    for (int i = 0; i < m; ++i) gathered[i] = pts[idx[start + i]];
    detail::projectChunk(p, gathered, m, cell, height);
    detail::scatterMax(cells, cell, height, m);
  }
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
  detail::unknownWhereEmpty(grid.data().data(), grid.size());
}

template <typename PointT>
void HeightGridProjection<PointT>::filter(pcl::PointCloud<pcl::PointXYZ>& grid_cloud) {
  HeightGrid grid;
  filter(grid);
  toPointCloud(grid, grid_cloud);
}

}  // namespace predmap

#define PCL_INSTANTIATE_HeightGridProjection(T) template class predmap::HeightGridProjection<T>;
