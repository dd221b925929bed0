#pragma once
/// \file pipeline.h
/// \brief Pipeline: one cycle of the framework, from a cloud (or a projected grid) to the
/// published PredictionMapSet.
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/filters/shadow_filling.h>
#include <predmap/mapping/global_map.h>
#include <predmap/pipeline/pipeline_config.h>
#include <predmap/pipeline/snapshot_pool.h>
#include <predmap/prediction/prediction_map_builder.h>
#include <predmap/segmentation/grid_normals.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>  // the types update() is instantiated for (PCL_XYZ_POINT_TYPES)
#include <Eigen/Geometry>

#include <memory>
#include <mutex>

namespace predmap {

/// Runs projection, median filter, shadow filling, normals, segmentation, detection (with
/// the splitting of detections that cover two tracks), tracking and prediction, publishes
/// the cycle's PredictionMapSet, and (every config.mapping.every-th cloud) integrates the
/// frame's static part into the global map.
///
/// Threading: update() is called from one thread. The snapshot it returns, and latest()
/// from any thread, is immutable; the next cycle builds into another slot of a pool, so a
/// planner holding a snapshot never sees a half-built map. After the first cycles a cycle
/// does not allocate on the heap (as long as the scene's object count does not grow).
class Pipeline {
public:
  using Ptr = std::shared_ptr<Pipeline>;

  /// Throws predmap::Error naming a parameter out of range.
  explicit Pipeline(const PipelineConfig& config = PipelineConfig());
  const PipelineConfig& config() const { return config_; }
  /// Changes config.depth_smoothing for the next cloud updates: 0 for clouds that are not
  /// in their camera's frame (a cloud already in the map frame has no rays to smooth along).
  /// Throws predmap::Error outside [0, 1].
  void setDepthSmoothing(float noise);

  /// The static environment for shadow filling (nullptr: none, or one the pipeline starts
  /// itself when config.mapping is enabled). With online mapping the pipeline updates it
  /// during update(); it must not be changed elsewhere meanwhile. Throws predmap::Error
  /// for a map whose voxels do not fit the grid (smaller than a quarter of a cell or larger
  /// than 10 cells); the map is then not set.
  void setGlobalMap(GlobalMap::Ptr map);
  /// Whether voxels of this size (m) fit cells of this size: within [a quarter of a cell,
  /// 10 cells], with 0.01% of slack for a float cell size (10 x 0.005f is below 0.05).
  static bool voxelsFitCells(double voxel, double cell) {
    return voxel >= 0.9999 * cell / 4 && voxel <= 1.0001 * 10 * cell;
  }
  const GlobalMap::Ptr& globalMap() const { return map_; }
  /// Cloud frames integrated into the global map, and those left out for a pose jump.
  std::size_t integratedFrames() const { return integrated_frames_; }
  std::size_t jumpedFrames() const { return jumped_frames_; }

  /// One cycle from a cloud in the sensor frame and the sensor's pose in the map frame.
  /// Throws predmap::Error, and changes nothing, for a null or empty cloud, a cloud
  /// without a finite point, a non-finite pose, or a stamp that is not finite or not
  /// later than the previous cycle's; the tracks and the published snapshot stay as they were.
  template <typename PointT>
  PredictionMapSet::ConstPtr update(const typename pcl::PointCloud<PointT>::ConstPtr& cloud,
                                    const Eigen::Isometry3f& sensor_pose, double stamp);
  /// One cycle from an already projected grid (raw heights, NaN unknown) of the
  /// configured geometry. Same errors for the stamp and the geometry.
  PredictionMapSet::ConstPtr update(const HeightGrid& raw, double stamp);

  /// The grid the next cycle runs on: config.grid until the grid moves.
  const GridGeometry& grid() const { return grid_; }
  /// Moves the grid by whole cells (rows, cols): the new origin is the old one plus `by`
  /// cells. The tracks keep their map positions (their cells are re-indexed), and the next
  /// cycle's raster from the global map shifts with the grid. A top-view update() must then
  /// come in the new geometry. Throws predmap::Error for a move of more than 10^6 cells.
  void moveGrid(const Index& by);
  /// Moves the grid (by whole cells) if its centre is more than config.follow.margin from
  /// config.follow.ahead metres ahead of a robot at `robot` heading `heading` (rad, from +x);
  /// returns whether it moved. With config.follow.enabled, each cloud update does this with
  /// the sensor's position and optical axis; call it yourself for a robot pose from
  /// odometry or top-view updates. Throws predmap::Error for a non-finite pose.
  bool follow(const Position& robot, float heading);
  /// Times the grid moved, and by how many cells (rows, cols) it has moved in all.
  std::size_t gridMoves() const { return grid_moves_; }
  const Index& gridOffset() const { return grid_offset_; }

  /// The last published snapshot (nullptr before the first cycle); thread-safe.
  PredictionMapSet::ConstPtr latest() const;
  /// The last cycle's stage times.
  const StageTimes& timings() const { return times_; }

  /// The last cycle's intermediate results, for output and inspection.
  const HeightGrid& rawHeights() const { return raw_; }
  const HeightGrid& heights() const { return filtered_; }
  const MaskGrid& filledCells() const { return filled_; }
  const SegmentationResult& segmentation() const { return seg_; }
  const std::vector<Object>& objects() const { return objects_; }
  const ObjectTracker& tracker() const { return tracker_; }

  /// Forgets the tracks and the last stamp and puts the grid back at config.grid (the
  /// global map stays).
  void reset();

private:
  struct ProjectorBase {
    virtual ~ProjectorBase() = default;
  };
  template <typename PointT>
  struct Projector;

  void checkStamp(double stamp) const;
  /// The whole-cell move that brings the grid's centre to `centre`, or none while it is
  /// within config.follow.margin of it.
  Index moveToward(const Position& centre) const;
  /// The move that follows a cloud's sensor pose: follow.ahead along its optical axis (z)
  /// on the floor (the sensor itself for a camera looking straight down).
  Index followMove(const Eigen::Isometry3f& sensor_pose) const;
  /// Whether this cloud frame is integrated: the rate, and no pose jump since the last one.
  bool shouldIntegrate(const Eigen::Isometry3f& sensor_pose);
  /// The cycle from raw_; sensor_pose: a cloud's (nullptr for a top view), integrated into
  /// the global map when map_it.
  PredictionMapSet::ConstPtr runFromRaw(double stamp, double projection_ms,
                                        const Eigen::Isometry3f* sensor_pose, bool map_it);
  /// The cells (offsets in grid_) that the points within config.view_edge_pixels of an
  /// organized cloud's image border fall in, into edge_cells_ (none for other clouds).
  template <typename PointT>
  void collectViewEdge(const pcl::PointCloud<PointT>& cloud, const Eigen::Isometry3f& pose);
  /// Sets each object's at_view_edge (a cell of it is at or next to an edge cell, or on the
  /// grid's outermost cells) and its cut.
  void flagViewEdge();
  /// Sets o's at_view_edge, far_reach and view_moved from edge_mask_ (image: the image's
  /// borders too) and the grid's border (see Object).
  void describeCut(Object& o, bool image) const;
  /// Static, and tracked for config.mapping.confirm_static seconds (or a full history).
  bool confirmedStatic(const Track& track) const;
  /// Integrates measured_ without the cells of objects not confirmed static.
  void integrate(const Eigen::Vector3f& sensor_origin);

  PipelineConfig config_;
  GridGeometry grid_;  // config_.grid moved by grid_offset_
  Index grid_offset_ = Index::Zero();
  std::size_t grid_moves_ = 0;
  GlobalMap::Ptr map_;
  std::unique_ptr<ProjectorBase> projector_;  // the projection of the last point type
  MedianFilter3x3 median_;
  ShadowFilling shadow_;
  HoleFilling holes_;
  GridNormals normals_;
  PlanarSegmentation segmentation_;
  ObjectDetection detection_;
  ObjectSplitting splitting_;
  ObjectTracker tracker_;
  PredictionMapBuilder builder_;
  SnapshotPool<PredictionMapSet> pool_;
  HeightGrid raw_, filtered_;
  HeightGrid projected_;  // a cloud's projection, swapped into raw_ only once it is accepted
  HeightGrid measured_;   // the median-filtered heights before any filling, for mapping
  MaskGrid exclude_;      // cells left out of mapping (moving objects and their margin)
  MaskGrid filled_;
  std::vector<std::uint32_t> edge_cells_;   // collectViewEdge's cells, this frame
  std::vector<std::uint8_t> edge_borders_;  // per edge cell: the bit of the border it is near
  // The image's borders (edge_mask_'s bits), then the grid's: its first and last column
  // (least and greatest x) and row (y). An object the grid's border cuts reaches beyond
  // it: a grid that moves with a walking camera cuts the objects it leaves behind.
  enum Border { kTop, kBottom, kLeft, kRight, kGridMinX, kGridMaxX, kGridMinY, kGridMaxY };
  // Per border: out of the view on the floor (the image's: this frame's).
  Eigen::Vector2f border_out_[8] = {{0.f, 0.f},  {0.f, 0.f}, {0.f, 0.f},  {0.f, 0.f},
                                    {-1.f, 0.f}, {1.f, 0.f}, {0.f, -1.f}, {0.f, 1.f}};
  bool grid_moved_ = false;  // since the last cycle (moveGrid): its border swept the scene
  // The camera moved since the last cloud (5 mm or a quarter of a degree: Object::view_moved).
  static constexpr float kViewMoveDistance = 0.005f, kViewMoveAngle = 0.25f * 3.14159265f / 180.f;
  bool view_moved_ = false, has_view_pose_ = false;
  Eigen::Isometry3f view_pose_ = Eigen::Isometry3f::Identity();
  MaskGrid edge_mask_;  // the edge cells' border bits, set only within flagViewEdge
  NormalGrid n_;
  SegmentationResult seg_;
  std::vector<Object> objects_;
  StageTimes times_;
  double last_stamp_ = -std::numeric_limits<double>::infinity();
  std::size_t cloud_frames_ = 0, integrated_frames_ = 0, jumped_frames_ = 0;
  bool has_last_pose_ = false;
  Eigen::Isometry3f last_pose_ = Eigen::Isometry3f::Identity();
  mutable std::mutex latest_mutex_;
  PredictionMapSet::ConstPtr latest_;
};

}  // namespace predmap

#ifdef PCL_NO_PRECOMPILE
#include <predmap/pipeline/impl/pipeline.hpp>
#endif
