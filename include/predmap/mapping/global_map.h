#pragma once
/// \file global_map.h
/// \brief GlobalMap: the static world as an OctoMap OcTree, built from clouds or online from
/// the pipeline's height grids, and the height raster that fills the local grid's unknown
/// cells. OctoMap stays behind a pimpl: this header does not include it.

#include <predmap/grid/grid_layer.h>

#include <pcl/point_cloud.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace predmap {

/// An occupancy OcTree of the static environment, with, per voxel that measurements ended
/// in, the mean measured height (so the raster is as precise as the measurements, not
/// quantized to voxel centres). The per-cycle query is heightRaster(), kept current
/// incrementally: an integration updates only the columns it changed.
class GlobalMap {
public:
  using Ptr = std::shared_ptr<GlobalMap>;
  using ConstPtr = std::shared_ptr<const GlobalMap>;

  /// Occupancy update model (probabilities, OctoMap's log-odds with clamping). The
  /// defaults make a voxel that stops being measured free after 4 observations that see
  /// through it (clamp_max 0.8 -> 1.39 log-odds, a miss -0.41), and a new surface occupied
  /// at its first hit.
  struct Occupancy {
    double prob_hit = 0.7;
    double prob_miss = 0.4;
    double clamp_min = 0.12;
    double clamp_max = 0.8;
  };

  /// Online integration of a height grid (integrateHeights).
  struct Integration {
    /// An occupied voxel counts as seen through only if its bottom lies this far above its
    /// column's measured height, metres: the surface's own voxel and noise are kept. The
    /// cells within twice this of a column's highest cell make its hit.
    float clear_margin = 0.03f;
    /// Cells farther than this from the sensor are not integrated (depth noise grows with
    /// the square of the range), metres; <= 0: no limit.
    double max_range = 4.5;
    /// A cell is integrated only if at least this many cells of its 3x3 window (itself
    /// included) are known: a surface, even a sparse far floor's every other row, has
    /// three in a row. Lone cells are the noise's tail: at the far edge of an object's
    /// shadow, depth noise throws floor points toward the camera into the shadow, higher
    /// than the floor (and the median's upper-median rule for partial windows keeps the
    /// higher of two), so mapped they filled the shadow with phantoms 3-5 cm tall that
    /// became objects (`predmap_eval_tracking --random 20`, docs/results.md). 0 or 1:
    /// every known cell.
    int min_support = 3;
  };

  /// What one integrateHeights did.
  struct IntegrationStats {
    std::size_t columns = 0;  ///< voxel columns that received a measurement (rays cast)
    std::size_t cleared = 0;  ///< occupied voxels that the rays saw through (misses)
    std::size_t freed = 0;    ///< of those, the ones that became free
  };

  /// An empty map with the given voxel size (metres). Throws predmap::Error if not > 0.
  explicit GlobalMap(double resolution = 0.05);
  /// Deep copies (the tree is copied); moves are cheap.
  GlobalMap(const GlobalMap& other);
  GlobalMap& operator=(const GlobalMap& other);
  GlobalMap(GlobalMap&&) noexcept;
  GlobalMap& operator=(GlobalMap&&) noexcept;
  ~GlobalMap();

  /// Loads a .bt (binary OcTree) or .ot (full OcTree) file. Throws predmap::Error naming
  /// the file when it is missing, corrupt, or not an occupancy OcTree. A file that save()
  /// wrote keeps the voxels' measured heights (a block after the tree, which OctoMap's own
  /// readers ignore); a map from another OctoMap program has none: its raster holds voxel
  /// centres until the voxels are measured.
  static GlobalMap load(const std::string& path);
  /// Saves as .bt or .ot, chosen by the extension. Throws predmap::Error on failure.
  void save(const std::string& path) const;

  /// Throws predmap::Error for probabilities outside (0, 1), a hit <= 0.5, a miss >= 0.5,
  /// or clamp_min >= clamp_max.
  void setOccupancy(const Occupancy& o);
  Occupancy occupancy() const;

  /// Inserts a cloud given in the sensor frame, with the sensor's pose in the map frame:
  /// rays from the sensor origin free the space they cross and occupy their end points
  /// (octomap::OcTree::insertPointCloud, every voxel on every ray: thorough, ~100 ms per
  /// VGA frame at 5 cm; for offline map building). Points beyond max_range (if > 0) and
  /// non-finite points are skipped. Throws predmap::Error for a non-finite pose.
  template <typename PointT>
  void insertCloud(const pcl::PointCloud<PointT>& cloud, const Eigen::Isometry3f& sensor_pose,
                   double max_range = -1.0);
  /// The same for points already in the sensor frame.
  void insertPoints(const std::vector<Eigen::Vector3f>& points,
                    const Eigen::Isometry3f& sensor_pose, double max_range = -1.0);

  /// Online update from a height grid (map frame; NaN unknown) measured from the sensor
  /// origin. Per voxel column of the grid, the measured cells near its highest one give one
  /// hit, at their mean height (kept per voxel as its measured height, with the parts of
  /// its column measured at a surface below it). An occupied voxel
  /// above a column's measurement (by more than clear_margin) takes a miss when the ray
  /// from the sensor through it goes on to end on a surface measured behind it: the map's
  /// obstacles that vanished (a moved box) are cleared, those out of view are kept. Cells
  /// where exclude is non-zero (moving objects), outside [min_z, max_z] or beyond max_range
  /// are left out. Only voxels that the raster says can be occupied are looked up, so a
  /// frame costs well under a millisecond, not OctoMap's ~100 ms; the raster of heights'
  /// window is updated over the touched columns only. Throws predmap::Error for a
  /// non-finite origin, a band that is not finite and at most 4096 voxels high, an exclude
  /// mask of another geometry, a negative clear_margin or a min_support outside 0..9;
  /// nothing is changed then.
  IntegrationStats integrateHeights(const HeightGrid& heights, const MaskGrid* exclude,
                                    const Eigen::Vector3f& sensor_origin, float min_z, float max_z,
                                    const Integration& params);

  /// Per cell of the window, the height of the highest occupied voxel (with min_z <= its
  /// centre <= max_z, to leave out ceilings) in the voxel column that holds the cell's
  /// centre: the voxel's mean measured height, or its centre if it was never measured; NaN
  /// where the column holds no occupied voxel, or where integrateHeights last measured the
  /// cell's centre (to an eighth of a voxel) at a surface below that voxel (an object's
  /// edge voxel does not lend its height to the floor seen beside the object). Cached:
  /// integrateHeights updates it in place; a window of the same size moved by whole cells (a grid
  /// that follows the robot) shifts it and computes only the strips it entered; another window,
  /// another band or insertCloud recompute it in full. The reference stays valid until the next
  /// call with another window.
  const HeightGrid& heightRaster(const GridGeometry& window,
                                 float min_z = -std::numeric_limits<float>::infinity(),
                                 float max_z = std::numeric_limits<float>::infinity());

  /// Occupancy at a point: 1 occupied, 0 free, -1 unknown (never observed).
  int occupancyAt(const Eigen::Vector3f& p) const;
  /// The tree, read-only (include <octomap/OcTree.h> to use it).
  const octomap::OcTree& tree() const;
  double resolution() const;
  /// Nodes in the tree.
  std::size_t size() const;
  /// Increases with every change of the map.
  std::uint64_t revision() const;

private:
  struct Impl;
  explicit GlobalMap(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace predmap

#ifdef PCL_NO_PRECOMPILE
#include <predmap/mapping/impl/global_map.hpp>
#endif
