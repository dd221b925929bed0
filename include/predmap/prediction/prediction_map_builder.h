#pragma once
/// \file prediction_map_builder.h
/// \brief PredictionMapBuilder: the paper's section V, the maps of the next K time steps
/// from the current segmented grid and the tracks' motion models.
#include <predmap/prediction/edge_distance.h>
#include <predmap/prediction/prediction_map_set.h>
#include <predmap/segmentation/segment.h>
#include <predmap/tracking/object_tracker.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace predmap {

/// Builds a PredictionMapSet.
///
/// 1. The base map: the current grid with every dynamic object that was seen this frame
///    removed; its cells are filled from the global map's height raster (as for shadows)
///    or, where the raster does not know them, with the supporting plane (the largest
///    planar segment, which the object moved on). A filled cell within attach_tolerance of
///    the supporting plane joins the support's segment; others become non-planar.
/// 2. The base map's edge distances: to the nearest cell with a differently labelled
///    4-neighbour, capped at inflation_radius (EdgeDistance).
/// 3. Per dynamic track (seen within predict_unseen_frames frames), a footprint template: its
/// cells'
///    heights and a window of distances to the footprint, computed once; then per map k a
///    placement: the shift to its predicted position at t0 + k dt and a growth radius,
///    uncertainty_scale times the motion model's uncertainty at that time (capped at
///    max_growth), around the footprint. A map's cells differ from the base only under its
///    placements, so 20 maps cost 20 placements per object rather than 20 grids.
/// 4. The per-cell occupancy bitmask over the maps, from the placements.
class PredictionMapBuilder {
public:
  using Ptr = std::shared_ptr<PredictionMapBuilder>;
  struct Parameters {
    int maps = 20;                   ///< K predicted maps (plus the current one)
    double time_step = 0.5;          ///< dt, s: the paper's 10 s horizon with K = 20
    float inflation_radius = 0.15f;  ///< edge distances are capped here, m
    /// Footprints grow by this many times the motion model's uncertainty radius; 0 gives
    /// the paper's behaviour (the footprint as seen, pasted at the predicted position).
    float uncertainty_scale = 1.f;
    float max_growth = 0.3f;         ///< cap on the growth, m
    float attach_tolerance = 0.03f;  ///< filled cells this close to the support join it, m
    /// Fill uncovered cells the raster does not know with the supporting plane; if false
    /// they stay unknown.
    bool fill_from_support = true;
    /// Dynamic tracks missed for up to this many frames are still predicted.
    int predict_unseen_frames = 1;
    /// A passive object that decelerates (a sliding box, a rolling ball: MotionModel::Physics)
    /// is also placed where it would be if it decelerated this many standard errors harder
    /// than its fit (a second entry of the set for the same track, with the same template and
    /// growth), wherever that lies beyond the nominal placement's growth. A short track's
    /// deceleration is mostly its prior's guess, and a ball on a rougher floor stops on the
    /// path that the nominal prediction, and a growth capped at max_growth, left free.
    /// 0: off. At 2 (the default), camera-path planning collisions on random scenes 1-500
    /// fall from 6 to 2 of about 420 plans for one plan fewer, now that the planner's goal
    /// check takes any stance within its tolerance from the earliest arrival on
    /// (docs/results.md, session 19; before it, the horizon alone refused goals near where a
    /// ball might stop). A goal where a ball may come to rest is refused while it may.
    float early_stop_sigmas = 2.f;
  };

  PredictionMapBuilder() = default;
  explicit PredictionMapBuilder(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range (maps must be in
  /// [0, PredictionMapSet::kMaxMaps - 1]).
  void setParameters(const Parameters& p);
  /// Largest inflation radius and footprint growth, in cells of the grid.
  static constexpr int kMaxRadiusCells = 512;
  /// Throws predmap::Error if p's radii span more than kMaxRadiusCells cells of g.
  static void checkGrid(const Parameters& p, const GridGeometry& g);
  const Parameters& getParameters() const { return params_; }

  /// Builds the set of one cycle into out (whose storage is reused). grid and seg are the
  /// cycle's filtered (and shadow-filled) heights and segmentation, tracks the tracker's
  /// tracks after this frame's update, raster the global map's raster of the same
  /// geometry (or nullptr), stamp the cycle's time t0. Throws predmap::Error if the
  /// geometries differ or stamp is not finite.
  void build(const HeightGrid& grid, const SegmentationResult& seg,
             const std::vector<Track>& tracks, const HeightGrid* raster, double stamp,
             PredictionMapSet& out);

private:
  void removeObject(const Object& o, const HeightGrid* raster, const Segment* support,
                    PredictionMapSet::Data& out) const;
  void addTemplate(const Track& t, const Segment* support, double stamp,
                   PredictionMapSet::Data& out);
  void markOccupancy(PredictionMapSet::Data& out) const;
  /// m decelerating early_stop_sigmas standard errors harder, into early; false when m is
  /// not a passive object's decelerating parabola or the hypothesis is off.
  bool earlyStop(const MotionModel& m, MotionModel& early) const;
  /// The placements of model m for maps 0..K (positions relative to where m saw the object,
  /// at the template's centroid), with the growths of the K placements from growths_from
  /// on or, if it is negative, m's own.
  void addPlacements(const MotionModel& m, const Object& o, double stamp,
                     std::ptrdiff_t growths_from, PredictionMapSet::Data& out) const;

  Parameters params_;
  EdgeDistance edt_;
  std::vector<std::uint8_t> seeds_;
  std::vector<Object::Cell> footprint_;
};

}  // namespace predmap
