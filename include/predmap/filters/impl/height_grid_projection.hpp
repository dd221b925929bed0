#pragma once
/// \file height_grid_projection.hpp
/// \brief Template bodies of HeightGridProjection<PointT>.

#include <predmap/common/error.h>
#include <predmap/common/simd.h>
#include <predmap/filters/grid_cloud.h>
#include <predmap/filters/height_grid_projection.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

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

/// The cell offset of a point (fc, fr in cells, h its height), or -1 for one outside the
/// grid or the band. Non-finite coordinates make fc, fr or h NaN or infinite, so the single
/// range test rejects them too: no separate finiteness check. Branchless (bitwise &, not &&,
/// and selects), so that the loops that call it vectorize.
struct CellOffset {
  explicit CellOffset(const ProjectionParams& p)
      : cols(p.cols), rows(p.rows), min_z(p.min_z), max_z(p.max_z), stride(p.stride) {}
  int operator()(float fc, float fr, float h) const {
    const bool inside =
        (fc >= 0.f) & (fc < cols) & (fr >= 0.f) & (fr < rows) & (h >= min_z) & (h <= max_z);
    // Select before converting so that rejected NaN/huge values never overflow the int.
    const int c = static_cast<int>(inside ? fc : 0.f);
    const int r = static_cast<int>(inside ? fr : 0.f);
    return inside ? r * stride + c : -1;
  }
  // Copies, so that the kernels need not reload them after each store.
  float cols, rows, min_z, max_z;
  int stride;
};

/// Pass 1 over a chunk: the cell offset (or -1) and map height of every point, over plain
/// arrays so that it vectorizes.
template <typename PointT>
PREDMAP_SIMD_CLONES void projectChunk(const ProjectionParams& p, const PointT* __restrict pts,
                                      int n, int* __restrict cell, float* __restrict height) {
  // Locals, so the compiler need not reload the parameters after each store.
  const float cx0 = p.cx[0], cx1 = p.cx[1], cx2 = p.cx[2], ox = p.ox;
  const float cy0 = p.cy[0], cy1 = p.cy[1], cy2 = p.cy[2], oy = p.oy;
  const float cz0 = p.cz[0], cz1 = p.cz[1], cz2 = p.cz[2], oz = p.oz;
  const CellOffset offset(p);
  for (int i = 0; i < n; ++i) {
    const float x = pts[i].x, y = pts[i].y, z = pts[i].z;
    const float h = cz0 * x + cz1 * y + cz2 * z + oz;
    cell[i] = offset(cx0 * x + cx1 * y + cx2 * z + ox, cy0 * x + cy1 * y + cy2 * z + oy, h);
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
/// The smoothed path, pass 1 over an image row: each point rotated into the map frame
/// (col, row in cells and height, before the pose's offsets are added, in projectChunk's
/// order of operations) and its depth (NaN where z is not a positive finite depth). Returns
/// how many depths are at least `near` (an integer count, which vectorizes where a float
/// maximum, for NaN's sake, does not).
template <typename PointT>
PREDMAP_SIMD_CLONES int rotateRow(const ProjectionParams& p, const PointT* __restrict pts, int n,
                                  float near, float* __restrict col, float* __restrict row,
                                  float* __restrict up, float* __restrict depth) {
  const float cx0 = p.cx[0], cx1 = p.cx[1], cx2 = p.cx[2];
  const float cy0 = p.cy[0], cy1 = p.cy[1], cy2 = p.cy[2];
  const float cz0 = p.cz[0], cz1 = p.cz[1], cz2 = p.cz[2];
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int far = 0;
  for (int i = 0; i < n; ++i) {
    const float x = pts[i].x, y = pts[i].y, z = pts[i].z;
    col[i] = cx0 * x + cx1 * y + cx2 * z;
    row[i] = cy0 * x + cy1 * y + cy2 * z;
    up[i] = cz0 * x + cz1 * y + cz2 * z;
    const bool valid = (z > 0.f) & (z < kInf);
    depth[i] = valid ? z : std::numeric_limits<float>::quiet_NaN();
    far += valid & (z >= near);
  }
  return far;
}
/// One image row's smoothing factors (z_mean / z, see setDepthSmoothing) from the depths of
/// the rows above, at and below it, each with a NaN before its first and after its last
/// pixel; a neighbour counts where it lies within tolerance z^2 of the pixel's depth z
/// (height_grid_projection.cpp).
void smoothDepthRow(const float* up, const float* mid, const float* down, int n, float tolerance,
                    float* scale);
/// The smoothed path, pass 2: rotateRow's values scaled along their rays (scale nullptr:
/// as they are, which gives projectChunk's values to the bit), offset, and turned into cell
/// offsets (or -1) and heights as projectChunk does.
void placeRow(const ProjectionParams& p, const float* col, const float* row, const float* up,
              const float* scale, int n, int* cell, float* height);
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
void HeightGridProjection<PointT>::setDepthSmoothing(float noise) {
  if (!(noise >= 0.f) || !std::isfinite(noise))
    throw Error("HeightGridProjection::setDepthSmoothing: noise = " + std::to_string(noise) +
                " must be finite and >= 0 (sigma = noise z^2; 0 turns smoothing off)");
  smoothing_noise_ = noise;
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
bool HeightGridProjection<PointT>::smoothable() const {
  return smoothing_noise_ > 0.f && fake_indices_ && input_->isOrganized() &&
         static_cast<std::size_t>(input_->width) * input_->height == input_->size();
}

template <typename PointT>
void HeightGridProjection<PointT>::projectSmoothed(float* cells,
                                                   const detail::ProjectionParams& p) {
  const int w = static_cast<int>(input_->width), h = static_cast<int>(input_->height);
  // The image rows v - 1, v, v + 1 in a ring of three: rotateRow's rotated points (three
  // arrays a row) and depths (a NaN on either side); a fourth row of depths stays NaN, for
  // the rows beyond the image.
  const auto padded = static_cast<std::size_t>(w) + 2;
  smoothing_rows_.resize(3 * 3 * static_cast<std::size_t>(w));
  depth_rows_.assign(4 * padded, std::numeric_limits<float>::quiet_NaN());
  scale_row_.resize(static_cast<std::size_t>(w));
  cell_row_.resize(static_cast<std::size_t>(w));
  height_row_.resize(static_cast<std::size_t>(w));
  const auto rotated = [&](int v, int k) {  // k: 0 col, 1 row, 2 height
    return smoothing_rows_.data() + (3 * (v % 3) + k) * static_cast<std::size_t>(w);
  };
  const auto depth = [&](int v) { return depth_rows_.data() + (v % 3) * padded + 1; };
  const float* const outside = depth_rows_.data() + 3 * padded + 1;
  // Nearer than this, the noise is under half a cell: a row whose pixels and neighbours'
  // pixels all are is projected as it is.
  const float near = std::sqrt(0.5f * geometry_.resolution() / smoothing_noise_);
  // Three standard deviations of the difference of two depths, per z^2.
  const float tolerance = 3.f * std::sqrt(2.f) * smoothing_noise_;
  int far[3] = {0, 0, 0};  // per ring row: its pixels at least that far
  const PointT* pts = input_->points.data();
  const PointT* const end = pts + input_->size();
  const auto rotate = [&](int v) {
    // In chunks, each fetching the next chunk's points while it is rotated: a new frame's
    // cloud is not in cache, and this pass is the first to read it.
    const PointT* line = pts + static_cast<std::size_t>(v) * w;
    far[v % 3] = 0;
    for (int start = 0; start < w; start += detail::kProjectionChunk) {
      const int m = std::min(detail::kProjectionChunk, w - start);
      if (line + start + detail::kProjectionChunk < end)
        detail::prefetchChunk(line + start + detail::kProjectionChunk);
      far[v % 3] +=
          detail::rotateRow(p, line + start, m, near, rotated(v, 0) + start, rotated(v, 1) + start,
                            rotated(v, 2) + start, depth(v) + start);
    }
  };
  rotate(0);
  for (int v = 0; v < h; ++v) {
    if (v + 1 < h)
      rotate(v + 1);
    else
      far[(v + 1) % 3] = 0;
    const bool smooth = far[0] + far[1] + far[2] > 0;
    if (smooth)
      detail::smoothDepthRow(v > 0 ? depth(v - 1) : outside, depth(v),
                             v + 1 < h ? depth(v + 1) : outside, w, tolerance, scale_row_.data());
    detail::placeRow(p, rotated(v, 0), rotated(v, 1), rotated(v, 2),
                     smooth ? scale_row_.data() : nullptr, w, cell_row_.data(), height_row_.data());
    detail::scatterMax(cells, cell_row_.data(), height_row_.data(), w);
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
    if (smoothable())
      projectSmoothed(grid.data().data(), p);
    else if (fake_indices_)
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
