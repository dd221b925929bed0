#pragma once
/// \file object_detection.h
/// \brief ObjectDetection: the segments of a size range, merged where they touch, become
/// objects (the paper's section IV-A).

#include <predmap/segmentation/segment.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace predmap {

/// One detected object in one frame.
struct Object {
  double stamp = 0.0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< mean cell centre and height
  float area = 0.f;                                    ///< m^2
  float height = 0.f;  ///< highest cell above the supporting surface, m
  /// Share of its cells within flat_top_tolerance of its top (see describeTop): 0.6-0.9 for a
  /// box's flat top, 0.15-0.45 for a ball's dome (the tracker's guess of how it moves);
  /// 0 while its top is not described (no cells, or an object made by hand).
  float top_share = 0.f;
  /// Mean cell centre of those top cells, map frame: a box's top face or a ball's cap is
  /// seen whole from above and from a head camera alike, so this point moves with the
  /// object where the centroid of the seen cells drifts with the view.
  Position top_centre = Position::Zero();
  /// The point the tracker follows and predicts: top_centre when the top covers at least
  /// min_top_share of the cells (a flat top seen well), else the centroid (a dome, a far
  /// box whose top is a few grazing points, an object whose top is not described).
  Eigen::Vector2f trackedPoint(float min_top_share) const {
    return top_share > 0.f && top_share >= min_top_share ? top_centre
                                                         : Eigen::Vector2f(centroid.head<2>());
  }
  Position min = Position::Zero(), max = Position::Zero();  ///< bounding box, map frame
  /// The object's cells relative to its centroid's cell, with their heights, so that the
  /// prediction maps can paste it elsewhere.
  struct Cell {
    int dr, dc;
    float h;
  };
  std::vector<Cell> cells;
  Index cell = Index::Zero();           ///< the cell that cells are relative to (the centroid's)
  std::vector<std::uint32_t> segments;  ///< ids of the segments it is made of
  /// Cut by the border of the camera's image (set by the Pipeline from an organized cloud)
  /// or by the grid's (a cell of it on the grid's outermost cells: a grid that follows a
  /// walking camera leaves the objects it passes behind): part of it is out of view, so its
  /// centroid and top centre are not where its centre is, and they move as more or less of
  /// it comes into view.
  bool at_view_edge = false;
  /// Directions on the floor for far_reach: d_k = (cos, sin)(2 pi k / kReachDirections).
  static constexpr int kReachDirections = 16;
  static Eigen::Vector2f reachDirection(int k) {
    const float angle = 2.f * static_cast<float>(M_PI) * static_cast<float>(k) / kReachDirections;
    return Eigen::Vector2f(std::cos(angle), std::sin(angle));
  }
  /// How far it reaches along each d_k, map frame: the largest d_k . p over its cell centres
  /// p. Set with at_view_edge, and only for the directions within 40 degrees of straight
  /// away from the borders that cut it (NaN for the rest, and for an object not cut): those
  /// are the reaches of faces the border does not come near, which change only when the
  /// object moves, while its centroid also moves as the view reveals or hides more of it.
  std::array<float, kReachDirections> far_reach = nanReach();
  /// Cut, and the camera or the grid moved since the last frame (set by the Pipeline): only
  /// a moving border reveals or hides part of a standing object (a still one's centroid
  /// stays put).
  bool view_moved = false;
  static std::array<float, kReachDirections> nanReach() {
    std::array<float, kReachDirections> r;
    r.fill(NAN);
    return r;
  }
};

/// Sets o.top_share and o.top_centre from o.cells (relative to o.cell on grid): its top is
/// the cells within tolerance of its top height, which is the height that 5% of its cells
/// reach, to 1 cm (not the highest cell: a noise spike does not move the top). Leaves both as they
/// are if o has no cells.
void describeTop(const GridGeometry& grid, float tolerance, Object& o);

/// Turns a segmentation into objects. The supporting surface is the largest planar
/// segment (the floor or a table). Every other segment smaller than max_area is a
/// candidate, but for planar pieces at the support's height and tilt (floor); touching candidates
/// larger together than max_area are floor or wall, and the cells of the others are candidate
/// cells, and so are the support's cells beside a raised one (below: the floor beside an object,
/// whose 3x3 normals see its side). Candidate cells that rise at least min_rise / 2 above the
/// support ("raised") and touch
/// (4-neighbourhood) form one object, since a box is a planar top plus a non-planar rim; a low
/// candidate cell (a rim on the floor, or the floor between two close objects, which the normals'
/// windows make non-planar) joins the object nearest to it through low cells (a band between two
/// objects is cut down its middle), or none, so it never bridges two objects into one. Raised
/// neighbours across a step (a low non-planar cell beside one more than step_height above it) are
/// not joined, and a part with two peaks that each rise valley_depth above the saddle between them
/// is two parts. Of the parts so kept apart within one group of touching segments, those lower than
/// split_height stay with the group's largest part, unless a step set them apart and they
/// cover min_area. An object is kept when its area is in [min_area, max_area] and it
/// rises at least min_rise above the support (and, seen from a sensor, range_rise d^2).
class ObjectDetection {
public:
  using Ptr = std::shared_ptr<ObjectDetection>;

  struct Parameters {
    float min_area = 0.005f;  ///< m^2: smaller is noise (0.005 m^2 = 12 cells at 2 cm)
    float max_area = 1.5f;    ///< m^2: larger is floor or wall
    float min_rise = 0.03f;   ///< m above the support
    /// Seen from a sensor (detect's sensor_origin), an object also rises at least range_rise
    /// d^2 above the support, d its centroid's distance from the sensor (m): three standard
    /// deviations of a structured-light camera's depth noise (0.002 d^2) after the 3x3
    /// median, so that a patch of far floor noise (4 cm at 4.5 m) is no object; up to 3.5 m
    /// min_rise decides. 0: off.
    float range_rise = 0.0025f;
    /// Parts of one group of touching segments that the low cells keep apart are separate
    /// objects when they rise this far above the support, m; a lower part (the fringe of
    /// a depth camera's striped far floor, a bit of rim) stays with the group's largest.
    float split_height = 0.08f;
    /// Raised neighbours whose heights differ by more than this are not joined when the
    /// lower one is below split_height and not planar, m: a cable guard against a wall, a
    /// kerb against a box, two people joined by their low fringe. Such a low part is an
    /// object of its own when it covers min_area (not a fringe of the taller one).
    float step_height = 0.25f;
    /// Two peaks of one part that each rise this far above the lowest cell on the highest
    /// path between them (a saddle: two people shoulder to shoulder) are two objects when
    /// each covers min_area, m; 0: never. A box, a ball or a person with a raised arm has no
    /// such saddle.
    float valley_depth = 0.4f;
    /// Cells this close below an object's highest cell count as its top (Object::top_share), m.
    float flat_top_tolerance = 0.03f;
    /// A group of touching segments that stands apart (more than 3 cells from every other
    /// group's cells, in rows plus columns), whose raised cells are one 4-connected piece
    /// within step_height (and below valley_depth) of each other and whose low cells each
    /// touch a raised one, is its object with the support's cells beside the raised ones,
    /// without the cell-level passes: no step, saddle, corner join or search for low cells can
    /// change it. The same objects, their cells in row order. false: every group through the
    /// cell-level passes (to test the shortcut against them).
    bool isolated_shortcut = true;
  };

  ObjectDetection() = default;
  explicit ObjectDetection(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error naming a parameter out of range.
  void setParameters(const Parameters& p);
  const Parameters& getParameters() const { return params_; }

  /// Detects the objects of one frame; sensor_origin (map frame), if given, raises the rise
  /// an object needs with its range (Parameters::range_rise). raw, if given, is the grid's
  /// heights as measured (before the median filter and any filling; unknown where nothing was
  /// seen; Pipeline::rawHeights): raised cells that touch at a corner join when a cell beside
  /// that corner is unseen (diagonalBridge), so that the thin faces a camera sees of a box at
  /// the border of its view stay one object; without raw, the unknown cells of grid are the
  /// unseen. Throws predmap::Error if the segmentation's or raw's grid differs from the
  /// height grid's.
  void detect(const HeightGrid& grid, const SegmentationResult& seg, double stamp,
              std::vector<Object>& objects, const Eigen::Vector3f* sensor_origin = nullptr,
              const HeightGrid* raw = nullptr);

private:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  // slot_'s values: a candidate's index k, with kRaised set for a raised cell; kEmpty for a
  // grid cell that is no candidate, kBorder for the frame of padding around the grid (so
  // that a neighbour's lookup needs no bounds check). Both are above any index k.
  static constexpr std::uint32_t kRaised = 0x80000000u, kEmpty = 0x7fffffffu, kBorder = 0x7ffffffeu;
  /// Whether s is a piece of the floor: planar, tilted less than 10 degrees from the
  /// support and with its centroid within min_rise of it (a depth camera's far floor
  /// breaks into strips tilted a few degrees, which would join whatever they touch).
  bool isFloorPiece(const Segment& s, const Segment* support, const Eigen::Vector3f& base) const;
  /// Unions touching candidate segments (not the support, not floor pieces, smaller than
  /// max_area) and counts each group's cells.
  void mergeTouchingSegments(const SegmentationResult& seg, const Segment* support,
                             const Eigen::Vector3f& base);
  /// Grows the per-candidate buffers for n candidates (with headroom: none once warm).
  void reserveCandidates(std::size_t n);
  /// Lists the cells of the groups within max_area and marks the raised ones.
  void markCandidates(const HeightGrid& grid, const SegmentationResult& seg,
                      const Eigen::Vector3f& base);
  /// One pass over the raised cells and their 4-neighbours: unions touching raised cells
  /// (steps kept apart); the support's cells beside a raised cell become low candidates of
  /// that cell's segment (the floor beside an object, which the segmentation gives the floor
  /// (its height is the floor's; PlanarSegmentation::Parameters::support_takes_edges), is
  /// where the object rises from it, so its extent does not depend on which of those cells
  /// the floor took); and the raised cells beside a low one are queued (queue_) to seed the
  /// search that gives the low cells to parts. support: the support's id, or 0 for none.
  void linkRaisedCells(const SegmentationResult& seg, std::uint32_t support);
  /// The ring's cells (ring_) as low candidates, after the others.
  void addRingCandidates(const HeightGrid& grid, const Eigen::Vector3f& base);
  /// Splits parts at saddles; gives each low cell to the nearest raised part.
  void connectRaisedCells();
  /// Gives the parts lower than split_height to their segment group's largest part.
  void mergeFringeParts();
  /// Sorts the placed candidates into groups (order_, group_begin_).
  void groupCells();

  Parameters params_;
  // Reused from frame to frame (no allocation once warm). slot_: per cell of the grid padded
  // by one cell on each side (slot_cols_ = cols + 2), the cell's candidate or kEmpty (reset
  // after each frame, so nothing is cleared per frame) or kBorder; everything else is per
  // candidate (k), small enough to stay in cache.
  std::vector<std::uint32_t> slot_;
  std::uint32_t slot_rows_ = 0, slot_cols_ = 0;
  /// Sizes slot_ for g (all kEmpty inside a kBorder frame) unless it already is.
  void prepareSlots(const GridGeometry& g);
  std::vector<std::uint32_t> seg_parent_,
      group_cells_;  // union-find over segment ids; cells per root
  struct Candidate {
    std::uint32_t cell, p, r, c, segment;  // offset, padded offset (slot_), row, column, segment id
    bool raised;                           // above_ >= min_rise / 2
    bool planar;                           // its segment is planar
  };
  /// The slot of the diagonal neighbour of the cell at padded offset p, grid offset cell
  /// (row_step: +-slot_cols_, col_step: +-1, as unsigned offsets) when it is a raised cell
  /// that touches it across an unseen corner: neither cell completing their 2 x 2 square is
  /// raised and one of them was not measured (NaN in the raw heights); else kEmpty. A box at
  /// the far border of a camera's view shows two faces edge on, one cell wide, which meet at
  /// its corner, and a face seen at a slant is a staircase of cells that touch at corners;
  /// beside them is the box's unseen top. Two objects seen apart have measured floor or low
  /// cells on both sides of such a corner.
  std::uint32_t diagonalBridge(std::uint32_t p, std::uint32_t cell, std::uint32_t row_step,
                               std::uint32_t col_step) const {
    const std::uint32_t s = slot_[p + row_step + col_step];
    if (!(s & kRaised) || ((slot_[p + row_step] | slot_[p + col_step]) & kRaised)) return kEmpty;
    // The completing cells' grid offsets (inside the grid: so is the raised diagonal).
    const std::uint32_t grid_row_step = row_step == slot_cols_ ? slot_cols_ - 2 : 2 - slot_cols_;
    return std::isnan(raw_[cell + col_step]) || std::isnan(raw_[cell + grid_row_step]) ? s : kEmpty;
  }
  /// Whether raised neighbours a and b are kept apart (Parameters::step_height).
  bool isStep(std::uint32_t a, std::uint32_t b) const {
    // The difference first: almost always within step_height, a branch that predicts well
    // (which of two neighbours is lower is a coin toss on a noisy top).
    if (!(std::abs(above_[a] - above_[b]) > params_.step_height)) return false;
    const std::uint32_t lo = above_[a] < above_[b] ? a : b;
    return above_[lo] < params_.split_height && !cand_[lo].planar;
  }
  /// A group of candidates' sums, in one pass (sumGroup).
  struct GroupSums {
    std::uint64_t r = 0, c = 0;  // of the cells' rows and columns
    double h = 0.0;              // of their heights
    float top_above = -INFINITY;
  };
  /// The group's cells into o.cells, relative to the centroid's cell (o.cell); o's bounds.
  void writeCells(const GridGeometry& g, const std::uint32_t* first, const std::uint32_t* last,
                  const float* h, const GroupSums& sums, Object& o) const;
  static GroupSums sumGroup(const Candidate* cand, const float* above, const std::uint32_t* first,
                            const std::uint32_t* last, const float* h);
  /// The object of cell-level group k (order_, group_begin_), into objects[found++] if it is
  /// one.
  void emitGroup(const GridGeometry& g, const float* h, std::size_t k, double stamp,
                 const Eigen::Vector3f* sensor_origin, std::vector<Object>& objects,
                 std::size_t& found);
  /// Whether the group of count cells with these sums is an object (area, rise, and the
  /// range rise from sensor_origin if given); its centroid.
  bool keepGroup(const GridGeometry& g, std::size_t count, const GroupSums& sums,
                 const Eigen::Vector3f* sensor_origin, Eigen::Vector3f& centroid) const;
  /// Whether segment s is a candidate of a group within max_area (markCandidates' cells).
  bool isKept(const Segment& s);

  // The shortcut for groups that stand apart (object_detection_isolated.cpp,
  // Parameters::isolated_shortcut).
  struct Isolated {
    std::uint32_t root;                          // its segment group's root
    int r0, c0, r1, c1;                          // its segments' bounding box, cells
    std::uint32_t segments_begin, segments_end;  // its segment ids in iso_segments_
    std::uint32_t mask_begin;                    // its mask and ring in iso_mask_ and iso_ring_
    std::uint32_t spans_begin;                   // the spans of its rows lo_r..hi_r in iso_spans_
    std::uint32_t count;  // its cells: its segments' and the support's beside them
    int lo_r, hi_r;       // its box's rows and one more on each side, within the grid
    GroupSums sums;       // their sums (the heights' once written: writeIsolatedCells)
  };
  struct Span {
    int first = INT32_MAX, last = INT32_MIN;  // columns (none: first > last)
  };
  /// Lists the kept groups that stand apart and takes their cells (isolated_, iso_of_):
  /// markCandidates then leaves their segments out.
  void selectIsolatedGroups(const HeightGrid& grid, const SegmentationResult& seg,
                            const Eigen::Vector3f& base, std::uint32_t support);
  /// Whether isolated_[index] qualifies (Parameters::isolated_shortcut); if so, its mask, its
  /// ring of support cells, their count, spans and sums.
  bool takeIsolatedCells(const HeightGrid& grid, const SegmentationResult& seg,
                         const Eigen::Vector3f& base, std::uint32_t support, std::uint32_t index);
  /// Whether the raised cells of a mask (rows x cols, a frame of kMargin around them, width w)
  /// are one 4-connected piece (runs of each row joined with the previous row's).
  bool maskIsOnePiece(const std::uint32_t* mask, std::uint32_t w, std::uint32_t rows,
                      std::uint32_t cols);
  /// The object of an isolated group, into objects[found++] if it is one.
  void emitIsolated(const GridGeometry& g, const float* h, Isolated& iso, double stamp,
                    const Eigen::Vector3f* sensor_origin, std::vector<Object>& objects,
                    std::size_t& found);
  /// An isolated group's cells into o.cells, relative to the centroid's cell, in row order;
  /// o.cell and o's bounds. Returns the sum of their heights.
  double writeIsolatedCells(const GridGeometry& g, const float* h, const Isolated& iso,
                            Object& o) const;
  std::vector<Isolated> isolated_;
  std::vector<std::uint32_t> iso_of_;        // per segment id: its entry of isolated_, or kNone
  std::vector<std::uint32_t> iso_segments_;  // the isolated groups' segment ids
  // Per isolated group, over its box with a frame of kMargin cells: its segments' cells,
  // raised or low (iso_mask_), and the support's cells beside the raised ones (iso_ring_), as
  // the row kernels flag them (object_detection_detail.h).
  std::vector<std::uint32_t> iso_mask_, iso_ring_;
  std::vector<Span> iso_spans_;    // per isolated group's row: the span of its cells
  std::vector<Span> raised_span_;  // takeIsolatedCells: per row, the span of the raised cells
  std::vector<std::uint32_t> run_begin_, run_end_, run_parent_;  // maskIsOnePiece
  std::vector<std::uint32_t> near_;       // selectIsolatedGroups: the groups near another
  std::vector<std::uint32_t> seg_first_;  // per segment id: its first candidate k

  std::vector<Candidate> cand_;            // per k
  std::vector<float> above_;               // per k: height above the support (apart: read most)
  std::vector<std::uint32_t> parent_;      // per k: union-find over candidates (kNone: unplaced)
  std::vector<std::uint32_t> queue_;       // breadth-first search
  std::vector<std::uint32_t> part_cells_;  // per part root: cells
  std::vector<std::uint32_t> roots_;       // the parts' roots, in index order
  std::vector<float> part_top_;            // per part root: highest above the support
  std::vector<float> part_low_;            // per part root: lowest raised, in splitAtSaddles
  std::vector<std::uint32_t> principal_;   // per segment group root: its largest part
  std::vector<std::uint32_t> group_of_, cand_group_,
      fill_;  // per root: group; per k: group; per group: next slot
  std::vector<std::uint32_t> order_, group_begin_;  // candidates (k) by group; group starts
  std::vector<std::pair<std::uint32_t, std::uint32_t>> steps_;  // raised neighbours kept apart
  std::vector<std::uint8_t> stepped_;  // per part root: on the low side of a step
  float cell_area_ = 0.f;              // of this frame's grid, m^2
  const float* raw_ = nullptr;         // the raw heights' cells during detect (diagonalBridge)
  std::vector<std::uint32_t> bin_start_, by_height_;  // splitAtSaddles' counting sort
  struct RingCell {
    std::uint32_t cell, p, r, c, segment;  // the support's cell; its raised neighbour's segment
  };
  std::vector<RingCell> ring_;                 // linkRaisedCells
  std::vector<float> group_low_, group_high_;  // per segment group root: raised heights' range
  bool may_split_ = false;  // some group's range spans valley_depth (markCandidates)
  /// Joins the cells of the parts tall enough for a saddle again, from the highest down,
  /// keeping apart two peaks that each rise valley_depth above where they meet.
  void splitAtSaddles();
  /// The highest top of the parts tall enough for a saddle (-inf if none); their ranges in
  /// part_top_ and part_low_.
  float tallPartsTop();
  bool isTallPart(std::uint32_t root) const {
    return part_top_[root] - part_low_[root] >= params_.valley_depth;
  }
};

}  // namespace predmap
