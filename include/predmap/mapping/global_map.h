#pragma once
/// \file global_map.h
/// \brief GlobalMap: the static world as an OctoMap OcTree, built from clouds at a low
/// rate, and the height raster that fills the local grid's unknown cells.

#include <predmap/grid/grid_layer.h>

#include <octomap/OcTree.h>
#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>

namespace predmap {

/// An occupancy OcTree of the static environment. Mapping runs at a low rate (insert a
/// cloud now and then); the per-cycle query is heightRaster(), cached per window.
class GlobalMap {
public:
  using Ptr = std::shared_ptr<GlobalMap>;
  using ConstPtr = std::shared_ptr<const GlobalMap>;

  /// An empty map with the given voxel size (metres). Throws predmap::Error if not > 0.
  explicit GlobalMap(double resolution = 0.05);
  /// Deep copies (the tree is copied); moves are cheap.
  GlobalMap(const GlobalMap& other);
  GlobalMap& operator=(const GlobalMap& other);
  GlobalMap(GlobalMap&&) noexcept = default;
  GlobalMap& operator=(GlobalMap&&) noexcept = default;
  ~GlobalMap() = default;

  /// Loads a .bt (binary OcTree) or .ot (full OcTree) file. Throws predmap::Error naming
  /// the file when it is missing, corrupt, or not an occupancy OcTree.
  static GlobalMap load(const std::string& path);
  /// Saves as .bt or .ot, chosen by the extension. Throws predmap::Error on failure.
  void save(const std::string& path) const;

  /// Inserts a cloud given in the sensor frame, with the sensor's pose in the map frame:
  /// rays from the sensor origin free the space they cross and occupy their end points
  /// (octomap::OcTree::insertPointCloud). Points beyond max_range (if > 0) and non-finite
  /// points are skipped. Throws predmap::Error for a non-finite pose.
  template <typename PointT>
  void insertCloud(const pcl::PointCloud<PointT>& cloud, const Eigen::Isometry3f& sensor_pose,
                   double max_range = -1.0);

  /// Per cell of the window, the height of the highest occupied voxel in the cell's column
  /// (its centre, so within half a voxel of the surface) with min_z <= z <= max_z (to
  /// leave out ceilings); NaN where the column holds no
  /// occupied voxel or lies outside the map. The raster is cached and recomputed only when
  /// the map, the window or the band changed; the reference stays valid until then.
  const HeightGrid& heightRaster(const GridGeometry& window,
                                 float min_z = -std::numeric_limits<float>::infinity(),
                                 float max_z = std::numeric_limits<float>::infinity());

  octomap::OcTree& tree() { return *tree_; }
  const octomap::OcTree& tree() const { return *tree_; }
  double resolution() const { return tree_->getResolution(); }
  /// Increases with every change of the map.
  std::uint64_t revision() const { return revision_; }
  /// Marks the tree changed after direct edits through tree().
  void touch() { ++revision_; }

private:
  explicit GlobalMap(std::unique_ptr<octomap::OcTree> tree) : tree_(std::move(tree)) {}
  void insertScan(const octomap::Pointcloud& scan, const Eigen::Isometry3f& sensor_pose,
                  double max_range);
  void computeRaster(const GridGeometry& window, float min_z, float max_z);

  std::unique_ptr<octomap::OcTree> tree_;
  std::uint64_t revision_ = 0;
  // Cache of the last raster.
  HeightGrid raster_;
  std::uint64_t raster_revision_ = ~std::uint64_t{0};
  float raster_min_z_ = 0.f, raster_max_z_ = 0.f;
};

template <typename PointT>
void GlobalMap::insertCloud(const pcl::PointCloud<PointT>& cloud,
                            const Eigen::Isometry3f& sensor_pose, double max_range) {
  octomap::Pointcloud scan;
  scan.reserve(cloud.size());
  for (const PointT& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) scan.push_back(p.x, p.y, p.z);
  insertScan(scan, sensor_pose, max_range);
}

}  // namespace predmap
