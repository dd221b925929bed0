#pragma once
// GlobalMap's private state, shared by global_map.cpp (files, offline insertion),
// global_map_raster.cpp (the raster), global_map_integration.cpp (online integration of
// height grids) and global_map_columns.cpp (the integration's per-column hits).
#include "voxel_table.h"

#include <predmap/mapping/global_map.h>

#include <octomap/OcTree.h>

#include <iosfwd>
#include <limits>
#include <string>

namespace predmap {

struct GlobalMap::Impl {
  explicit Impl(double resolution) : tree(resolution) {}

  /// The mean measured height of the measurements that ended in a voxel.
  struct Surface {
    // Which of the voxel's 8 x 8 sub-cells (bit 8 * y + x, each an eighth of the voxel on
    // a side) were last measured below it, at another surface (the floor beside an
    // object's edge voxel, which holds the object over part of its 5 cm only), and that
    // surface's mean measured height. The raster gives a cell whose centre lies in such a
    // sub-cell that height instead of the voxel's: a voxel's whole column of cells took
    // the object's height (a remembered box grew by up to 4 cm into the floor beside it
    // once a head camera no longer saw that floor, and the swing of a foot set down there
    // was blocked). Cells never measured: see unseen. Offline insertion and maps saved
    // before this existed: none.
    std::uint64_t beside = 0;
    // Which sub-cells the voxel's first measurement left unknown in the shadow of its top
    // (inShadowOf: behind an object's far face), cleared sub-cell by sub-cell as later
    // measurements reach them; the raster leaves such a sub-cell's cell unknown. The voxel's
    // height there is a guess, and a wrong one: behind a box seen from its front it grew the
    // box by up to 4 cm into its own shadow, an object of its own once a walking camera had
    // left the box behind. Cells unknown for other reasons (past the view's border, a gap
    // between a far floor's rows) keep the voxel's height, a fair guess there. Voxels first
    // measured whole, offline insertion and maps saved before this existed: none.
    std::uint64_t unseen = 0;
    float z = 0.f;
    float below_z = HeightGrid::kUnknown;
    std::int16_t n = 0;        // samples in the mean, capped so that the mean follows slow changes
    std::int16_t below_n = 0;  // the same for below_z
    // Hits since the voxel's last miss (or since offline insertion / loading): once they
    // reach the clamping range, the voxel sits at clamp_max and a hit changes nothing, so
    // integrateHeights skips the tree descent.
    std::int16_t hits = 0;
  };
  static constexpr int kMaxSurfaceSamples = 8;

  octomap::OcTree tree;
  detail::VoxelTable<Surface> surface;
  std::uint64_t revision = 0;

  // The raster cache: heights, and per cell the z key of its column's top voxel (-1: none).
  HeightGrid raster;
  std::vector<int> top_key;
  bool raster_valid = false;
  float raster_min_z = 0.f, raster_max_z = 0.f;

  // Scratch of integrateHeights, kept to avoid allocations per call.
  struct Column {
    int top = -1;  // z key of the measured surface's voxel (of the mean below)
    float max = -std::numeric_limits<float>::infinity();  // the highest cell in range
    float min = std::numeric_limits<float>::infinity();   // the lowest
    float sum = 0.f;                                      // the cells near max
    int n = 0;
    bool missed = false;  // one of its voxels took a miss
  };
  std::vector<Column> columns;
  /// measureBeside's: of a column, the sub-cells (Surface::beside) of the cells near its
  /// highest, of all the used cells in range below those and of its unknown cells in the
  /// shadow of its highest (inShadowOf); the sum and count of the used cells below that lie
  /// near its lowest.
  struct Beside {
    std::uint64_t near_cells = 0, below_cells = 0, shadow_cells = 0;
    float below_sum = 0.f;
    int below_n = 0;
  };
  std::vector<octomap::OcTreeKey> misses;  // the voxels seen through, each once
  std::vector<std::uint8_t> support;       // per cell, the known cells of its 3x3 window
  std::vector<std::uint8_t> across;        // per cell, the known cells of its row's three
  // measureColumns' scratch: per cell column (row_*) and per voxel column of one voxel row
  // (acc_*, row_gathered).
  std::vector<float> row_x2, row_top, row_value, row_gathered, acc_max, acc_min, acc_sum;
  std::vector<int> acc_count;
  // Which voxel column each raster cell belongs to (the one holding the cell's centre) and
  // back, computed once per window so that every path (full raster, integration, column
  // updates) agrees on cells whose centres lie on a voxel border.
  /// Raster cells rows r0..r1, columns c0..c1.
  struct CellRange {
    int r0 = 0, r1 = -1, c0 = 0, c1 = -1;
    bool empty() const { return r0 > r1 || c0 > c1; }
  };
  struct WindowKeys {
    int key_x0 = 0, key_y0 = 0;         // the keys of cell column 0 and row 0
    std::vector<int> col_key, row_key;  // per cell column (row): its x (y) key
    std::vector<int> first_col,
        last_col;  // per x key - key_x0: its cell columns (first > last: none)
    std::vector<int> first_row, last_row;
    // For measureColumns: run_cells[j * keysX() + x] is the j-th cell column of x key
    // x's run, or the pad cell (the grid's column count) past the run's end; run_width is
    // the longest run; cell_column[c] is cell column c's x key - key_x0.
    std::vector<int> run_cells, cell_column;
    int run_width = 1;
    // Sub-cell bits (Surface::beside) per cell column and row in its voxel: the sub-cells
    // its area overlaps (a measurement marks them, so that a voxel whose cells were all
    // measured is marked whole wherever the grid's cells fall in it) and the sub-cell of
    // its centre (the raster's test: with sub-cells under half a cell, a measured cell's
    // marks never reach a neighbour's centre). Columns: the x bits in every byte; rows:
    // whole bytes.
    std::vector<std::uint64_t> col_area, row_area, col_centre, row_centre;
    /// Whether cell (r, c)'s centre lies in a sub-cell of beside (Surface::beside).
    bool inSubCells(std::uint64_t beside, int r, int c) const {
      return (beside & col_centre[static_cast<std::size_t>(c)] &
              row_centre[static_cast<std::size_t>(r)]) != 0;
    }
    void build(const GridGeometry& g, const octomap::OcTree& tree);
    void buildSubCellBits(const GridGeometry& g, double res);
    /// The cells of voxel column (x, y) of the window (x, y from its first keys).
    int cellCount(int x, int y) const {
      return (last_col[static_cast<std::size_t>(x)] - first_col[static_cast<std::size_t>(x)] + 1) *
             (last_row[static_cast<std::size_t>(y)] - first_row[static_cast<std::size_t>(y)] + 1);
    }
    int keysX() const { return static_cast<int>(first_col.size()); }
    int keysY() const { return static_cast<int>(first_row.size()); }
    /// The cells of the voxel columns with keys kx0..kx1, ky0..ky1 (clamped to the window).
    CellRange cells(int kx0, int kx1, int ky0, int ky1) const;
  };
  WindowKeys keys;
  // Scratch of shiftRaster, kept to avoid allocations per shift.
  WindowKeys old_keys;
  HeightGrid shifted;
  std::vector<int> shifted_top;
  std::vector<char> bad_rows, bad_cols;  // per new row (column): computed from the tree

  void writeSurfaces(std::ostream& out) const;
  /// Reads the measured heights that follow the tree, if any; throws predmap::Error
  /// (prefixed by what) for a corrupt block.
  void readSurfaces(std::istream& in, const std::string& what);
  /// Adds a measured height to the voxel's mean; returns the entry.
  Surface& addSurfaceSample(const octomap::OcTreeKey& key, float z);
  /// Adds a column's measureBeside to its hit voxel's entry (Surface::beside, below_z,
  /// unseen), just after addSurfaceSample.
  static void addBeside(Surface& s, const Beside& b);
  /// Hits that take a voxel from clamp_min to clamp_max under the current model.
  int saturatingHits() const;
  /// The raster height of raster cell (r, c) whose column's top is an occupied voxel with
  /// entry s (nullptr: never measured, or a pruned leaf): the voxel's measured mean,
  /// below_z where the cell was measured below it (Surface::beside), unknown where no
  /// measurement reached it (Surface::unseen); its centre if never measured.
  float rasterHeight(const Surface* s, const octomap::OcTreeKey& key, int r, int c) const;
  bool rasterMatches(const GridGeometry& window, float min_z, float max_z) const;
  /// The raster of window g: shifted from the cached one when g is that window moved by
  /// whole cells (same size and band), else computed in full.
  void computeRaster(const GridGeometry& g, float min_z, float max_z);
  /// Moves the raster with its window: new cell (r, c) takes old cell (r + by.row,
  /// c + by.col); the strips the window entered are computed from the tree.
  void shiftRaster(const GridGeometry& g, const Index& by);
  /// Computes the raster cells of a range from the tree (its occupied leaves there).
  void computeCells(const CellRange& cells);
  /// Re-derives the top of one voxel column from the tree, searching down from its
  /// previous top or hit_top (the z key of a new hit, -1 none), whichever is higher, and
  /// writes it to the raster cells whose centres lie in the column.
  void updateColumn(octomap::key_type kx, octomap::key_type ky, int hit_top);
  /// Writes the top z key (-1 none) and rasterHeight to the raster cells of a voxel
  /// column; s: the top voxel's entry, if known (else looked up).
  void writeColumn(octomap::key_type kx, octomap::key_type ky, int top, const Surface* s = nullptr);
  /// Step 1 of integrateHeights (global_map_columns.cpp): per voxel column of the window
  /// (columns, sized for it), the highest and lowest used cell within max_range (max,
  /// min), and the sum and count of the used cells within 2 clear_margin below the
  /// highest. Used: in [min_z, max_z], not excluded, and with min_support known cells in
  /// its 3x3 window.
  void measureColumns(const HeightGrid& heights, const MaskGrid* exclude,
                      const Eigen::Vector3f& sensor_origin, float min_z, float max_z,
                      const Integration& params);
  /// What measureColumns takes a cell for.
  struct MeasureBand {
    Eigen::Vector3f origin = Eigen::Vector3f::Zero();  // the sensor's
    float min_z = 0.f, max_z = 0.f, near_top = 0.f;
    double max_range2 = 0.0;
    std::uint8_t min_support = 0;
  };
  MeasureBand band_;  // the last measureColumns'
  /// Grid row r's cells for a pass of measureColumns (0: the highest and lowest; 1: near
  /// the highest, row_top): their heights where used, else NaN, and the pad cell
  /// value[cols] the same.
  void judgeRow(const HeightGrid& heights, const MaskGrid* exclude, int r, int pass,
                const MeasureBand& band, float* value) const;
  /// Adds a judged row to the voxel row's columns (acc_*), each column its cells in order.
  void reduceRow(int pass, const float* value);
  /// After measureColumns, which cells of voxel column (x, y) of the window (x, y from its
  /// first keys) are which, cell by cell: for a column whose cells are not all near its
  /// highest (an object's edge, a shadow, the view's border: a few percent of the columns),
  /// or whose voxel holds sub-cells measured below it or not reached. Uses measureColumns'
  /// band and support.
  Beside measureBeside(const HeightGrid& heights, const MaskGrid* exclude, int x, int y,
                       const Column& col) const;
  /// Whether unknown cell (r, c) lies in the shadow of a surface at height top: the first
  /// known cell toward the sensor (within kShadowReach cells: a side face seen obliquely
  /// casts its shadow along the ray) is at top's height (within near_top), and the first
  /// known cell beyond it (within kFloorReach: a 0.6 m box seen from 3 m casts a 2 m
  /// shadow) lies lower. Cells unknown for another reason (past the view's border, a gap
  /// between the rows of a surface seen at a grazing angle) are not: their voxel's height
  /// there stays a fair guess.
  bool inShadowOf(const HeightGrid& heights, int r, int c, float top) const;
  static constexpr int kShadowReach = 8, kFloorReach = 150;
  /// The raster's top z key of the voxel column (kx, ky), -1 none or outside the window.
  int windowTop(int kx, int ky) const;
  /// Whether the ray from the sensor o through the voxel centre p ends on a surface that
  /// heights measured behind p (the sensor saw through p); false where it leaves the grid
  /// or crosses more than a few unknown cells first.
  bool seenThrough(const HeightGrid& heights, const Eigen::Vector3d& o, const Eigen::Vector3d& p,
                   double res);
  /// The z keys of the band [raster_min_z, raster_max_z] (voxel centres inside it).
  int bandTopKey() const;
  int bandBottomKey() const;
};

}  // namespace predmap
