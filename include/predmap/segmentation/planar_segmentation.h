#pragma once
/// \file planar_segmentation.h
/// \brief PlanarSegmentation: region growing over grid normals into planar segments, then
/// non-planar ones (the paper's section III).

#include <predmap/segmentation/segment.h>

#include <memory>
#include <vector>

namespace predmap {

/// Segments a height grid with its normals (GridNormals).
///
/// 1. Seeds: a cell whose normal is within max_slope of vertical and whose 4 neighbours'
///    normals are all within seed_angle of its own; once every such seed has grown, a
///    second pass seeds the cells left with grow_angle in place of seed_angle (a small
///    top under noise may hold no strict seed).
/// 2. Planar growing from each seed (in raster order), 4-connected: an unlabelled
///    neighbour joins if its normal is within max_slope of vertical and within grow_angle
///    of the normal of the cell it is reached from, so large, slightly curved regions stay
///    one segment. A neighbour without a normal (next to an unknown cell or the grid
///    border) but with a height within attach_tolerance of that cell's joins as a leaf,
///    which may attach one more such cell by the same test (the grid's corners touch only
///    border cells) and no further: surfaces reach up to shadows and the grid border, and
///    never creep along a shadow's rim onto another surface.
/// 3. While growing, the sums of a least-squares plane fit are accumulated; a grown region
///    whose standard deviation of distances to its plane exceeds max_deviation, or with
///    fewer than min_planar_cells cells, becomes non-planar (unless, with at least
///    min_plateau_cells, its rim falls away on most sides: a small object's flat top).
/// 4. Touching grown regions that lie on one plane are one region, classified again by 3:
///    noise can tilt a few normals of a flat top by more than grow_angle, so that it grows
///    from two seeds into two regions (or a region and a remnant too small to be planar).
///    Two touching regions join when the mean height step between their touching cells
///    and the RMS distance of each one's cells to their union's plane are at most
///    coplanar_ratio times the larger of their deviations (at least coplanar_floor), and
///    the union's deviation stays within max_deviation: a step or a crease of more than
///    about twice the noise keeps them apart. Two regions each under min_planar_cells (a
///    small top split by noise, which has no other way to be planar, and whose deviations
///    are themselves uncertain) join within on_plane_ratio times it, step 6's tolerance.
/// 5. A low step's top that joined a large planar segment (the 3x3 normals of a 5 cm step
///    on a 2 cm grid tilt both of its sides alike, so noise can bridge the edge) is split
///    off: the segment's cells more than plateau_step / 2 above its plane, connected, with
///    at least min_plateau_cells and a rim that falls away, become a segment of their own.
/// 6. Cells that no region took but that lie on a planar segment's plane join it: an
///    unlabelled cell next to it, with a normal within max_slope of vertical and a height
///    within on_plane_ratio times its deviation (at least coplanar_floor) of its plane
///    (under noise, a few cells inside a top have normals tilted past grow_angle from
///    all their neighbours'). An edge cell, whose window spans the drop, lies off the plane.
///    The support (the largest planar segment) also takes such cells whose normals are steep
///    (support_takes_edges): the floor beside an object, whose window spans the object's side.
///    Before that, a planar segment's cell that lies off its plane by more than that
///    tolerance and plateau_step, and within tolerance of a touching planar segment's
///    plane parallel to its own (step_parallel_deg), moves to that segment: a low step's
///    rim that the floor grew into (its normals, smoothed over 3x3, bridged the edge) goes
///    to the step's top.
/// 7. All remaining known cells are grown into non-planar segments by 4-connectivity.
/// 8. A small top that held no seed (a post's top under noise: its 3x3 normals, each window
///    near the rim, scatter by 30-60 degrees) is judged by its heights: in a non-planar
///    segment of min_plateau_cells to 4 min_planar_cells cells, the cells within
///    plateau_step of its median height, if they are at least 3/4 of it, become a planar
///    segment when they fit a plane within max_deviation, stand within plateau_max_tilt
///    of level, rise as a raised plateau (step 3) and do not bulge: a ball's cap, whose
///    distances to its plane fall by more than plateau_step from its middle to its rim
///    (fitted against the squared distance from its centre), stays non-planar.
/// There is no cap on the number of segments.
class PlanarSegmentation {
public:
  using Ptr = std::shared_ptr<PlanarSegmentation>;
  using ConstPtr = std::shared_ptr<const PlanarSegmentation>;

  /// Defaults: tuned with the paper's noise protocol (docs/results.md): with them, 100% of
  /// 10 000 fig5 maps with 2 cm of Gaussian height noise are robustly segmented after the
  /// 3x3 median. The angles are wide because 3x3 normals of a noisy 2 cm grid scatter by
  /// about 10 degrees; object edges (a 0.1 m step tilts the edge normals by ~68 degrees)
  /// stay far outside them.
  struct Parameters {
    /// Seed test: the largest angle between a cell's normal and its 4 neighbours', degrees.
    float seed_angle_deg = 22.f;
    /// Growing test: the largest angle between a cell's normal and the normal of the
    /// neighbour it is reached from, degrees.
    float grow_angle_deg = 28.f;
    /// The largest angle of a planar cell's normal from vertical, degrees (steeper
    /// surfaces cannot be stood on).
    float max_slope_deg = 42.f;
    /// A grown region whose distances to its least-squares plane have a larger standard
    /// deviation is non-planar, metres (catches large smooth objects such as a big ball).
    float max_deviation = 0.02f;
    /// A grown region with fewer cells is non-planar (too small to stand on; also the top
    /// cap of a ball), unless it is a raised plateau (below).
    int min_planar_cells = 50;
    /// A smaller region of at least this many cells is still planar when it is a raised
    /// plateau: the top of a small object (a 0.16 m post, a small box), whose grown top
    /// stays under min_planar_cells once the median and the edge normals round its rim.
    /// A plateau's rim falls away: from at least plateau_rim_share of its outer sides,
    /// a cell within plateau_reach (m) outwards is unknown or more than plateau_step (m)
    /// below the region's mean height, and its plane is within plateau_max_tilt_deg of
    /// level (the plane of 12-25 cells under 2 cm of noise tilts by up to ~20 degrees).
    /// Patches of floor noise fail this (their surroundings are at their height), and so
    /// do steeper patches (a ball's flank, a top carved at a grazing angle); a ball's cap
    /// seen from above or the side within 25 degrees passes, harmless to a planner since
    /// such a region holds no foot at 2 cm. 0 turns the rule (and step 5) off.
    int min_plateau_cells = 12;
    float plateau_step = 0.03f;
    float plateau_reach = 0.06f;
    float plateau_rim_share = 0.75f;
    float plateau_max_tilt_deg = 25.f;
    /// Height difference up to which a cell without a normal joins a neighbouring
    /// surface, metres.
    float attach_tolerance = 0.03f;
    /// Step 4: touching regions whose step and distances to their union's plane are
    /// within this many times their larger deviation join; 0 turns the step off.
    float coplanar_ratio = 2.f;
    /// Steps 4 and 6: the tolerance on a noise-free grid (deviation 0), metres.
    float coplanar_floor = 0.005f;
    /// Step 6: cells this many times a planar segment's deviation from its plane join it;
    /// 0 turns the step off.
    float on_plane_ratio = 3.f;
    /// Step 6: a cell moves from one planar segment to another only if their planes are
    /// parallel within this angle, degrees (a step's faces; a 50-cell top's fit under 2 cm
    /// of noise tilts by a few degrees, a real scene's slanted faces by tens).
    float step_parallel_deg = 10.f;
    /// Step 6: the support (the largest planar segment: the floor) also takes the cells on
    /// its plane whose normals are steep, the floor beside an object: their 3x3 windows
    /// hold the object's side, so without this every object has a ring of non-planar floor
    /// cells around it (other planar segments keep their rims: taking them breaks each rim
    /// into many small segments).
    bool support_takes_edges = true;
  };

  PlanarSegmentation() { setParameters(Parameters()); }
  explicit PlanarSegmentation(const Parameters& p) { setParameters(p); }

  /// Throws predmap::Error naming the parameter for a value out of range.
  void setParameters(const Parameters& p);
  const Parameters& getParameters() const { return params_; }

  /// Segments grid (with normals computed from it). Throws predmap::Error if the normals'
  /// geometry differs from the grid's.
  void segment(const HeightGrid& grid, const NormalGrid& normals, SegmentationResult& out);

private:
  /// The sums of a least-squares plane fit z = a x + b y + c over a segment's cells,
  /// relative to the grid origin; a union's are the sums of its parts'.
  struct Moments {
    double n = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, yy = 0, xz = 0, yz = 0, zz = 0;
    std::uint32_t min_r = 0xffffu, min_c = 0xffffu, max_r = 0, max_c = 0;  // cell bounds
    Moments& operator+=(const Moments& o);
    /// The sums only: the bounds stay (the caller finds them again if they moved).
    Moments& operator-=(const Moments& o);
  };
  struct PlaneSums;
  /// Step 4: touching_ from the labels (one entry per touching pair of regions).
  void collectTouching(const HeightGrid& grid, const SegmentationResult& out);
  void mergeCoplanarRegions(const HeightGrid& grid, SegmentationResult& out);
  /// Relabels and lays out out's segments after step 4 (root_[id]: the id each joined).
  void joinRegions(const HeightGrid& grid, SegmentationResult& out);
  /// Step 6: planes_ from the planar segments; false if there is none.
  bool preparePlanes(const GridGeometry& g, const SegmentationResult& out);
  /// Step 6, first: a planar segment's cells off its plane that lie on a touching planar
  /// segment's move to it (moved_, absorbed_).
  void moveOffPlaneCells(const HeightGrid& grid, SegmentationResult& out);
  void absorbOnPlaneCells(const HeightGrid& grid, SegmentationResult& out);
  /// Lays out out.cells again with absorbed_'s cells appended to their segments' ranges.
  void appendAbsorbed(const HeightGrid& grid, SegmentationResult& out);
  /// The moved cells' sums out of their old segments' moments_ (and bounds found again).
  void removeMovedSums(const HeightGrid& grid, SegmentationResult& out);
  void growPlanar(const HeightGrid& grid, int seed, SegmentationResult& out);
  void growNonPlanar(const HeightGrid& grid, int seed, SegmentationResult& out);
  /// Steps 1-2: planar regions from the strict seeds in raster order, then the relaxed ones.
  void growFromSeeds(const HeightGrid& grid, SegmentationResult& out);
  /// Step 7: the known cells still unlabelled, as non-planar regions.
  void growNonPlanarRest(const HeightGrid& grid, SegmentationResult& out);
  /// Sums s's cells (packed in rc_), then applyFit and classify.
  void finishSegment(const HeightGrid& grid, Segment& s, bool planar, SegmentationResult& out);
  /// s's area, centroid, bounds, plane and deviation from its sums (moments_).
  void applyFit(const GridGeometry& g, Segment& s) const;
  /// s's class from its fit (and its rim, for a small one; packed: rc_ holds its cells).
  void classify(const HeightGrid& grid, Segment& s, bool planar, const SegmentationResult& out,
                bool packed);
  bool isRaisedPlateau(const HeightGrid& grid, const Segment& s, const SegmentationResult& out,
                       bool unknown_falls) const;
  void splitRaisedPlateaus(const HeightGrid& grid, SegmentationResult& out);
  void levelSeedlessTops(const HeightGrid& grid, SegmentationResult& out, std::size_t first);
  bool bulges(const GridGeometry& g, const Segment& s, const float* h) const;
  /// plane: the host's height over cell (r, c) is plane[0] + plane[1] r + plane[2] c.
  void splitHost(const HeightGrid& grid, std::size_t host_index, const Eigen::Vector3f& plane,
                 SegmentationResult& out);
  void packCells(const std::uint32_t* cells, std::uint32_t count, int cols);
  void computeFlags(const HeightGrid& grid, const NormalGrid& normals);
  bool isSeed(int rows, int cols, int r, int c, bool relaxed) const;

  Parameters params_;
  float cos_seed_ = 0.f, cos_grow_ = 0.f, cos_slope_ = 0.f, cos_plateau_tilt_ = 0.f,
        cos_step_parallel_ = 0.f;
  std::vector<std::uint8_t> flags_;  // per-cell tests, see computeFlags
  std::vector<float> nan_row_;
  std::vector<std::uint8_t> interior_row_;  // one row's kInterior bits, before they are set
  std::vector<CellClass> class_of_;         // class per segment id, for the class layer
  std::vector<std::uint32_t> rc_;  // packed (row << 16 | col) of the current segment's cells
  std::vector<std::uint32_t> raised_, parts_;  // splitRaisedPlateaus' candidates and components
  std::vector<float> heights_;                 // levelSeedlessTops: a segment's heights
  std::vector<std::uint32_t> relaxed_seeds_;   // cells that pass the grow_angle seed test only
  std::size_t cursor_ = 0;                     // cells taken so far in this call
  std::vector<Moments> moments_;               // per segment (id - 1), from finishSegment
  struct Touch {  // step 4: two touching regions (a < b), the summed height steps a -> b
    std::uint32_t a, b;
    float step;
    std::uint32_t count;  // touching cell pairs
  };
  std::vector<Touch> touching_;
  std::vector<std::uint32_t> root_, new_id_, fill_;  // step 4: union-find, relabelling
  std::vector<std::uint32_t> cells_copy_;
  std::vector<std::uint32_t> absorbed_, queue_;  // step 6: the cells taken; cells to look at
  struct PlaneRow {                              // step 6, per segment id: z over (r, c)
    float z0, zr, zc, tolerance;                 // tolerance < 0: not planar
  };
  std::vector<PlaneRow> planes_;
  struct Moved {  // step 6: a cell that moved from one planar segment to a touching one
    std::uint32_t cell, from;
  };
  std::vector<Moved> moved_;
  std::vector<std::uint32_t> lost_;  // step 6: cells each segment id lost to another
  std::vector<Segment> segments_copy_;
};

}  // namespace predmap
