#pragma once
/// \file prediction_map_set.h
/// \brief PredictionMapSet: the maps of one cycle for t0, t0 + dt, ..., t0 + K dt, as an
/// immutable snapshot that planners query by (x, y, t).
#include <predmap/grid/grid_layer.h>
#include <predmap/tracking/motion_predictor.h>

#include <Eigen/Core>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace predmap {

/// The maps of one cycle: map 0 is the current one (time t0, the objects where they were
/// seen), map k the prediction for t0 + k dt, k = 1..K.
///
/// Storage exploits that only the cells near moving objects differ between the maps: one
/// base map (the static scene: the dynamic objects removed and their cells filled, with
/// heights, labels, classes and edge distances) plus, per dynamic object, one footprint
/// template (its cells' heights and a distance-to-footprint window) and a placement per
/// map (a shift and a growth radius); a track may have a second entry with the same
/// template, its early-stop hypothesis (PredictionMapBuilder::Parameters::early_stop_sigmas),
/// after its first, nominal one. A query combines the base cell with the placements
/// of its map that cover it; materialize() writes out a full map. A per-cell occupancy
/// bitmask over the maps answers interval queries without touching the maps.
///
/// Once published (std::shared_ptr<const PredictionMapSet>) a set is never modified, so
/// any number of threads may query it while the next one is built. A set is made from a
/// Data (PredictionMapBuilder does, and load()), whose parts the set checks against each
/// other; a pool refills a set it owns through release() and assign(), keeping the storage.
/// Foothold tests over these queries are planning's (planning/foothold.h).
class PredictionMapSet {
public:
  using Ptr = std::shared_ptr<PredictionMapSet>;
  using ConstPtr = std::shared_ptr<const PredictionMapSet>;

  /// Label of cells covered by a predicted dynamic object (never a foothold).
  static constexpr std::uint32_t kDynamicLabel = 0xffffffffu;
  /// Label of cells that a removed dynamic object uncovered and that were filled with a
  /// height not on the supporting plane (from the global map).
  static constexpr std::uint32_t kFilledLabel = 0xfffffffeu;
  /// The occupancy bitmask has one bit per map.
  static constexpr int kMaxMaps = 64;
  /// The time step between maps is bounded (s): below a millisecond or above a minute it
  /// is a unit mistake, and the bound keeps every map index and step count in range.
  static constexpr double kMinTimeStep = 1e-3;
  static constexpr double kMaxTimeStep = 60.0;

  /// A dynamic object with its predictions.
  struct PredictedObject {
    int track_id = 0;
    MotionModel model;
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< where it was last seen
    float top = 0.f;  ///< its highest cell, m (the height of its grown ring)
    // The footprint template: a window of cells around the footprint at its last seen
    // position (origin = the window's first cell), holding per cell the distance to the
    // footprint in cells and the footprint's height (NaN outside it).
    Index window_origin = Index::Zero();
    int window_rows = 0, window_cols = 0;
    std::size_t window_offset = 0;
    std::size_t first_placement = 0;  ///< placements of maps 0..K
  };
  /// Where a dynamic object is in one map.
  struct Placement {
    Eigen::Vector2f position = Eigen::Vector2f::Zero();  ///< predicted centroid, map frame
    Index shift = Index::Zero();                         ///< cells from the template's position
    float growth = 0.f;  ///< radius added around the footprint for uncertainty, m
    float growth_cells = 0.f;
  };
  /// A map index for a time.
  struct MapIndex {
    int index = 0;
    bool before_start = false;    ///< t < t0: the current map is used
    bool beyond_horizon = false;  ///< t > t0 + K dt: the last map is used
  };
  /// Everything known about one cell in one map.
  struct CellState {
    float height = HeightGrid::kUnknown;
    std::uint32_t label = 0;
    CellClass cls = CellClass::Unknown;
    float edge_distance = 0.f;  ///< m, capped at inflationRadius()
    bool dynamic = false;       ///< covered by a predicted dynamic object
  };
  /// Everything a set holds. The base layers share one grid; per object, its template
  /// window lies in window_distance and window_height (of equal size) and its mapCount()
  /// placements in placements, first_placement on.
  struct Data {
    double t0 = 0.0;
    double dt = 0.5;               ///< the time step, in [kMinTimeStep, kMaxTimeStep]
    int maps = 0;                  ///< K + 1, in [1, kMaxMaps]
    float inflation_radius = 0.f;  ///< m; edge distances are capped there
    HeightGrid base_height;
    LabelGrid base_label;
    ClassGrid base_class;
    DistanceGrid base_edge;
    GridLayer<std::uint64_t> occupancy;  ///< bit k: a placement of map k covers the cell
    std::vector<PredictedObject> objects;
    std::vector<Placement> placements;
    std::vector<float> window_distance;  ///< cells, per template cell
    std::vector<float> window_height;    ///< NaN outside the footprint
  };

  /// An empty set (no maps: a planner rejects it).
  PredictionMapSet() = default;
  /// Takes data over; throws predmap::Error as assign() does.
  explicit PredictionMapSet(Data data) { assign(std::move(data)); }
  /// Replaces the contents with data. Throws predmap::Error naming the disagreement (and
  /// leaves the set empty) if t0 is not finite, dt, maps or the inflation radius is out of
  /// range, a layer's grid is not the heights', or the objects' windows or placements lie
  /// outside their arrays.
  void assign(Data data);
  /// Moves the contents out, so that their storage can be refilled; the set is empty then.
  Data release();

  const GridGeometry& geometry() const { return d_.base_height.geometry(); }
  double stamp() const { return d_.t0; }
  double timeStep() const { return d_.dt; }
  /// K + 1: the current map and K predictions.
  int mapCount() const { return d_.maps; }
  double horizon() const { return d_.t0 + (d_.maps - 1) * d_.dt; }
  double mapTime(int k) const { return d_.t0 + k * d_.dt; }
  float inflationRadius() const { return d_.inflation_radius; }

  /// The map for time t: the nearest map time (ties round up), clamped to [0, K]; before
  /// t0 the current map, past the horizon the last map, flagged. NaN gives map 0 with
  /// before_start set.
  MapIndex mapIndex(double t) const;

  /// The state of a cell in map k (0 <= k < mapCount()); cells outside the grid are
  /// unknown.
  CellState cell(const Index& i, int k) const;
  /// The states of the cells (row, c0..c1) in map k, as cell() gives them, into out[0 ..
  /// c1 - c0]: a foothold test's row at once. The cells must lie in the grid and k in
  /// [0, mapCount()).
  void rowSpan(int row, int c0, int c1, int k, CellState* out) const;
  /// Queries by position and time (see mapIndex for the time).
  CellState at(const Position& p, double t) const;
  float height(const Position& p, double t) const { return at(p, t).height; }
  CellClass cellClass(const Position& p, double t) const { return at(p, t).cls; }
  float edgeDistance(const Position& p, double t) const { return at(p, t).edge_distance; }

  /// Whether a placement of map k covers any cell of the box [lo, hi] (inclusive) with
  /// its template window: where none does, cell(i, k) is baseCell(i), which a scan over
  /// many cells (a foothold test) reads directly.
  bool placementsTouch(const Index& lo, const Index& hi, int k) const;
  /// The base map's state of cell i (inside the grid): cell(i, k) without the objects.
  CellState baseCell(const Index& i) const {
    const std::size_t off = geometry().offset(i);
    CellState s;
    s.height = d_.base_height.data().data()[off];
    s.label = d_.base_label.data().data()[off];
    s.cls = d_.base_class.data().data()[off];
    s.edge_distance = d_.base_edge.data().data()[off];
    return s;
  }

  /// Bit k is set if a predicted dynamic object covers the cell in map k (0 outside).
  std::uint64_t occupancy(const Index& i) const {
    return geometry().contains(i) ? d_.occupancy.data().data()[geometry().offset(i)] : 0u;
  }
  /// The bits of the maps from the one at or before t1 to the one at or after t2 (clamped
  /// to the maps; past the horizon the last map counts): occupancy(i) & mapMask(t1, t2)
  /// is zero when no predicted object covers cell i during [t1, t2]. Throws
  /// predmap::Error if t2 < t1 or either is NaN.
  std::uint64_t mapMask(double t1, double t2) const;
  /// True if no predicted dynamic object covers p in any map from the one at or before t1
  /// to the one at or after t2 (conservative: the bracketing maps count). Past the horizon
  /// the last map counts. Throws predmap::Error if t2 < t1 or either is NaN.
  bool isFree(const Position& p, double t1, double t2) const;
  /// The earliest and latest map time at which a predicted dynamic object covers p;
  /// false (first, last untouched) if none does.
  bool occupiedInterval(const Position& p, double& first, double& last) const;

  /// Per predicted track its nominal entry, and after it any hypothesis of the same track
  /// (same track_id; see the class comment).
  const std::vector<PredictedObject>& objects() const { return d_.objects; }
  /// The tracks the set predicts: objects() without the hypotheses.
  std::size_t predictedTracks() const;
  const Placement& placement(const PredictedObject& o, int k) const {
    return d_.placements[o.first_placement + k];
  }

  /// Writes map k in full (any of the outputs may be nullptr).
  void materialize(int k, HeightGrid* height, ClassGrid* classes, DistanceGrid* edge_distance,
                   LabelGrid* labels = nullptr) const;
  /// The base map: the static scene with the dynamic objects removed.
  const HeightGrid& baseHeights() const { return d_.base_height; }
  /// The occupancy bits of every cell (occupancy(i) as one layer, for scans of the grid).
  const GridLayer<std::uint64_t>& occupancyLayer() const { return d_.occupancy; }
  const ClassGrid& baseClasses() const { return d_.base_class; }
  const LabelGrid& baseLabels() const { return d_.base_label; }
  const DistanceGrid& baseEdgeDistance() const { return d_.base_edge; }

  /// Bytes held by the set's layers and templates.
  std::size_t memoryBytes() const;

  /// Saved prediction maps (src/prediction/prediction_map_file.cpp), so that a planner can
  /// run on them later or elsewhere (`predmap_process --save-maps`, `predmap_plan --maps`).
  /// Format version 1, little-endian, every field written one by one (no struct images):
  ///
  ///     "PREDMAPS" (8 bytes), u32 version = 1, u32 0x01020304 (byte order check)
  ///     f64 t0, f64 dt, i32 maps, f32 inflation_radius
  ///     f32 origin x, origin y, resolution; i32 rows, cols
  ///     u64 objects, placements (= objects * maps), template cells
  ///     the base layers, rows * cols each, in storage order: f32 height (NaN unknown),
  ///       u32 label, u8 class, f32 edge distance, u64 occupancy bits
  ///     per object: i32 track id, f32 centroid[3], f32 top, i32 window origin[2],
  ///       i32 window rows, cols, u64 window offset, u64 first placement, and its motion
  ///       model: u8 kind, u8 physics, f64 t_ref, since, f32 origin[2], direction[2],
  ///       f64 half_acceleration, initial_speed, stop_tau, rms_along, rms_across, i32 frames, f64
  ///       inv_normal[9] (column-major), f64 sigma_along, view_sigma, uncertainty_sigmas
  ///     per placement: f32 position[2], i32 shift[2], f32 growth, growth_cells
  ///     f32 template distances, then f32 template heights (template cells each)
  ///     u64 FNV-1a hash of every byte before it
  ///
  /// A set saved and loaded answers every query bit for bit as the original. Throws
  /// predmap::Error if the file cannot be written.
  void save(const std::string& path) const;
  void save(std::ostream& out) const;
  /// Throws predmap::Error naming what is wrong: a missing, truncated or overlong file, a
  /// wrong magic or version, a hash that does not match (corruption), or a field out of
  /// range (a grid over GridGeometry's cell limit, counts that disagree, a template
  /// outside its arrays).
  static ConstPtr load(const std::string& path);
  static ConstPtr load(std::istream& in, const std::string& name = "stream");

private:
  void applyPlacements(const Index& i, int k, CellState& s) const;

  Data d_;
};

}  // namespace predmap
