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
/// 4. A low step's top that joined a large planar segment (the 3x3 normals of a 5 cm step
///    on a 2 cm grid tilt both of its sides alike, so noise can bridge the edge) is split
///    off: the segment's cells more than plateau_step / 2 above its plane, connected, with
///    at least min_plateau_cells and a rim that falls away, become a segment of their own.
/// 5. All remaining known cells are grown into non-planar segments by 4-connectivity.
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
    /// such a region holds no foot at 2 cm. 0 turns the rule (and step 4) off.
    int min_plateau_cells = 12;
    float plateau_step = 0.03f;
    float plateau_reach = 0.06f;
    float plateau_rim_share = 0.75f;
    float plateau_max_tilt_deg = 25.f;
    /// Height difference up to which a cell without a normal joins a neighbouring
    /// surface, metres.
    float attach_tolerance = 0.03f;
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
  struct PlaneSums;
  void growPlanar(const HeightGrid& grid, int seed, SegmentationResult& out);
  void growNonPlanar(const HeightGrid& grid, int seed, SegmentationResult& out);
  void finishSegment(const HeightGrid& grid, Segment& s, bool planar,
                     SegmentationResult& out) const;
  bool isRaisedPlateau(const HeightGrid& grid, const Segment& s, const SegmentationResult& out,
                       bool unknown_falls) const;
  void splitRaisedPlateaus(const HeightGrid& grid, SegmentationResult& out);
  /// plane: the host's height over cell (r, c) is plane[0] + plane[1] r + plane[2] c.
  void splitHost(const HeightGrid& grid, std::size_t host_index, const Eigen::Vector3f& plane,
                 SegmentationResult& out);
  void packCells(const std::uint32_t* cells, std::uint32_t count, int cols);
  void computeFlags(const HeightGrid& grid, const NormalGrid& normals);
  bool isSeed(int rows, int cols, int r, int c, bool relaxed) const;

  Parameters params_;
  float cos_seed_ = 0.f, cos_grow_ = 0.f, cos_slope_ = 0.f, cos_plateau_tilt_ = 0.f;
  std::vector<std::uint8_t> flags_;  // per-cell tests, see computeFlags
  std::vector<float> nan_row_;
  std::vector<CellClass> class_of_;  // class per segment id, for the class layer
  std::vector<std::uint32_t> rc_;    // packed (row << 16 | col) of the current segment's cells
  std::vector<std::uint32_t> raised_, parts_;  // splitRaisedPlateaus' candidates and components
  std::vector<std::uint32_t> relaxed_seeds_;   // cells that pass the grow_angle seed test only
  std::size_t cursor_ = 0;                     // cells taken so far in this call
};

}  // namespace predmap
