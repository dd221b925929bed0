#pragma once
/// \file pipeline_config.h
/// \brief PipelineConfig: every stage's parameters, with defaults, in one struct; and the
/// per-stage times of a cycle.
#include <predmap/filters/hole_filling.h>
#include <predmap/grid/grid_geometry.h>
#include <predmap/mapping/global_map.h>
#include <predmap/prediction/prediction_map_builder.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/tracking/object_detection.h>
#include <predmap/tracking/object_splitting.h>
#include <predmap/tracking/object_tracker.h>

namespace predmap {

/// The online global map (paper Sec. V): the static scene learned from the clouds, which
/// fills the local grid's shadows and the cells that moving objects vacate.
struct GlobalMapping {
  /// Integrate the cloud updates' measured heights into the global map (one is created at
  /// the first cloud if none was set). Top-view updates (update(grid, stamp)) have no
  /// sensor origin and are never integrated.
  bool enabled = true;
  /// Voxel size of a map the pipeline creates, m.
  double resolution = 0.05;
  /// Integrate every N-th cloud frame (1 = every frame).
  int every = 2;
  /// Cells of detected objects whose track is not confirmed static (new or moving), grown
  /// by this margin, are left out, m; so moving objects never enter the map.
  float exclude_margin = 0.06f;
  /// A static track is confirmed (and its object integrated) only once it has been tracked
  /// this long, s (or for as many frames as a track keeps): a new object has a static
  /// model while it has moved less than the static distance, and a slow ball taken into
  /// the map in its first frames would stay there, in its own shadow, after it rolled on.
  double confirm_static = 0.5;
  GlobalMap::Integration integration;
  /// The occupancy model of a map the pipeline creates.
  GlobalMap::Occupancy occupancy;
  /// A frame whose sensor pose moved more than this from the previous frame's is not
  /// integrated (a localization jump would smear the map), m and degrees.
  float max_jump = 1.f;
  float max_jump_deg = 30.f;
};

/// A local grid that moves with the robot (grid_map's move semantics): the window keeps its
/// size and moves by whole cells, so every cell it keeps stays the same map position; the
/// tracks stay in map coordinates, and the area it enters is filled from the global map.
struct GridFollowing {
  /// Move the grid with each cloud's sensor pose (Pipeline::update); off: the grid stays
  /// where config.grid puts it unless Pipeline::follow or moveGrid move it.
  bool enabled = false;
  /// The grid's centre is kept this far ahead of the robot along its heading, m (2.5: the
  /// default grid, in front of a robot at the origin looking along +x).
  float ahead = 2.5f;
  /// The grid moves once its centre is more than this from where it should be, m: a small
  /// margin moves it often by a few cells, a large one rarely by many.
  float margin = 0.25f;
};

struct PipelineConfig {
  /// The local grid in the map frame: 200 x 200 cells of 2 cm (4 m x 4 m) in front of a
  /// robot at the origin looking along +x, the paper's map size. With follow, where the
  /// grid starts.
  GridGeometry grid{Position(0.5f, -2.f), 0.02f, 200, 200};
  GridFollowing follow;
  /// Points outside this band of map-frame heights are dropped by the projection, m.
  float height_band_min = -1.f, height_band_max = 2.5f;
  /// An object with a point within this many pixels of an organized cloud's image border is
  /// cut by it (Object::at_view_edge), and its track fits its motion without such frames
  /// once it has seen it whole (ObjectTracker::Parameters::whole_samples); 0: never.
  int view_edge_pixels = 2;
  /// The camera's depth noise, sigma = depth_smoothing z^2 at depth z (m): an organized
  /// cloud's depth is smoothed (each pixel's 3 x 3 window's mean of like depths) where that
  /// noise exceeds half a cell, before the projection (HeightGridProjection::setDepthSmoothing),
  /// which keeps a face seen beyond 3 m from smearing over the floor in front of it. 0: off
  /// (noise-free clouds, such as predmap_sim's without --noise; a cloud not in its camera's
  /// frame: Pipeline::setDepthSmoothing changes it per cloud).
  float depth_smoothing = 0.0025f;
  /// The 3x3 median filter (off only for noise-free input such as the simulator's).
  bool median_filter = true;
  /// Fill unknown cells from the global map (when one is set) and use its raster for the
  /// cells that removed dynamic objects uncover.
  bool shadow_filling = true;
  /// Bridge short gaps of unknown cells within a surface (sparse far rays) before normals;
  /// max_gap = 0 turns it off.
  HoleFilling::Parameters hole_filling;
  PlanarSegmentation::Parameters segmentation;
  ObjectDetection::Parameters detection;
  /// Detections that cover two tracks' predicted footprints are split between them.
  ObjectSplitting::Parameters splitting;
  ObjectTracker::Parameters tracker;
  MotionPredictor::Parameters motion;
  PredictionMapBuilder::Parameters prediction;
  GlobalMapping mapping;
};

/// Wall-clock time of each stage of one cycle, milliseconds.
struct StageTimes {
  double projection = 0, median = 0, shadow_filling = 0, hole_filling = 0, normals = 0,
         segmentation = 0, detection = 0, tracking = 0, prediction = 0, mapping = 0, total = 0;
};

}  // namespace predmap
