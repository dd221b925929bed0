#pragma once
/// \file height_grid_projection.h
/// \brief HeightGridProjection<PointT>: a PCL-style filter that projects a point cloud
/// through the sensor pose into a height grid (highest point per cell).

#include <predmap/grid/grid_layer.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <limits>
#include <memory>
#include <vector>

namespace predmap {

namespace detail {
struct ProjectionParams;
}

/// Projects each valid point of the input cloud through the sensor pose into the map frame
/// and keeps, per grid cell, the highest z that falls into it.
///
/// Usage, as with any PCL filter:
/// \code
///   predmap::HeightGridProjection<pcl::PointXYZ> proj;
///   proj.setInputCloud(cloud);            // organized or not; setIndices() is honoured
///   proj.setSensorPose(T_map_sensor);     // Eigen::Isometry3f
///   proj.setGridGeometry(geometry);
///   proj.setHeightBand(-0.1f, 2.0f);      // optional: drop below-floor noise and ceilings
///   predmap::HeightGrid grid;
///   proj.filter(grid);
/// \endcode
/// NaN/Inf points, points outside the grid and points outside the height band are skipped;
/// cells that receive no point are unknown (NaN). An empty or all-NaN cloud gives an
/// all-unknown grid. A non-finite pose or an unset geometry throws predmap::Error.
template <typename PointT>
class HeightGridProjection : public pcl::PCLBase<PointT> {
public:
  using Ptr = std::shared_ptr<HeightGridProjection<PointT>>;
  using ConstPtr = std::shared_ptr<const HeightGridProjection<PointT>>;
  using PointCloud = pcl::PointCloud<PointT>;

  HeightGridProjection() = default;

  /// Pose of the sensor (the cloud's frame) in the map frame. Throws predmap::Error if any
  /// entry is not finite.
  void setSensorPose(const Eigen::Isometry3f& pose);
  const Eigen::Isometry3f& getSensorPose() const { return pose_; }

  void setGridGeometry(const GridGeometry& geometry) { geometry_ = geometry; }
  const GridGeometry& getGridGeometry() const { return geometry_; }

  /// Keep only points with min_z <= z <= max_z in the map frame. Throws predmap::Error if
  /// min_z > max_z or either is NaN. Default: no band (all heights).
  void setHeightBand(float min_z, float max_z);
  float getMinHeight() const { return min_z_; }
  float getMaxHeight() const { return max_z_; }

  /// Smooths an organized cloud's depth before projecting it: each point moves along its
  /// ray to the mean depth of its 3 x 3 image window, where a neighbour farther than three
  /// standard deviations of the difference (3 sqrt(2) noise z^2) from its depth z, or
  /// missing, counts as the pixel itself. noise: the sensor's depth noise, sigma = noise z^2
  /// at depth z (a structured-light camera's); image rows whose pixels and neighbours'
  /// pixels all lie nearer than where that noise reaches half a cell are projected as they
  /// are. A face seen beyond 3 m then no longer smears over the floor in front of it (the
  /// highest point per cell is the noisiest). On a plane the mean is the pixel's own depth
  /// (to 0.03 mm at 4 m), and a depth jump beyond the tolerance (an occluding edge) is never
  /// averaged; one under it is, so a noise set far above the sensor's own blends small jumps
  /// (on fig5's noise-free clouds, 16 cells behind a ball's foot): set 0 for noise-free
  /// clouds. 0 (the default) turns it off. It needs the cloud in its sensor's frame (rays
  /// from the origin), organized (width x height = size) and without indices; other clouds
  /// are projected as they are. Throws predmap::Error for a negative or non-finite noise.
  void setDepthSmoothing(float noise);
  float getDepthSmoothing() const { return smoothing_noise_; }

  /// Computes the height grid (resized to the geometry; its storage is reused).
  void filter(HeightGrid& grid);
  /// Computes the height grid and returns its organized grid cloud (see grid_cloud.h).
  void filter(pcl::PointCloud<pcl::PointXYZ>& grid_cloud);

protected:
  using pcl::PCLBase<PointT>::input_;
  using pcl::PCLBase<PointT>::indices_;
  using pcl::PCLBase<PointT>::fake_indices_;
  using pcl::PCLBase<PointT>::initCompute;
  using pcl::PCLBase<PointT>::deinitCompute;

private:
  void projectAll(float* cells, const detail::ProjectionParams& p) const;
  void projectIndexed(float* cells, const detail::ProjectionParams& p) const;
  /// projectAll with setDepthSmoothing's smoothing, image row by image row.
  void projectSmoothed(float* cells, const detail::ProjectionParams& p);
  bool smoothable() const;

  Eigen::Isometry3f pose_ = Eigen::Isometry3f::Identity();
  GridGeometry geometry_;
  float min_z_ = -std::numeric_limits<float>::infinity();
  float max_z_ = std::numeric_limits<float>::infinity();
  float smoothing_noise_ = 0.f;
  // projectSmoothed's scratch, kept between calls so that a warm cycle allocates nothing:
  // three image rows of rotated points and of depths, one row of scales, cells and heights.
  std::vector<float> smoothing_rows_, depth_rows_, scale_row_, height_row_;
  std::vector<int> cell_row_;
};

}  // namespace predmap

#ifdef PCL_NO_PRECOMPILE
#include <predmap/filters/impl/height_grid_projection.hpp>
#endif
