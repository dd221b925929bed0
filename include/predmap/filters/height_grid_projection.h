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

  Eigen::Isometry3f pose_ = Eigen::Isometry3f::Identity();
  GridGeometry geometry_;
  float min_z_ = -std::numeric_limits<float>::infinity();
  float max_z_ = std::numeric_limits<float>::infinity();
};

}  // namespace predmap

#ifdef PCL_NO_PRECOMPILE
#include <predmap/filters/impl/height_grid_projection.hpp>
#endif
