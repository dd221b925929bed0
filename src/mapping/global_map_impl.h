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
    float z = 0.f;
    int n = 0;  // samples in the mean, capped so that the mean follows slow changes
    // Hits since the voxel's last miss (or since offline insertion / loading): once they
    // reach the clamping range, the voxel sits at clamp_max and a hit changes nothing, so
    // integrateHeights skips the tree descent.
    int hits = 0;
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
    float sum = 0.f;                                      // the cells near max
    int n = 0;
    bool missed = false;  // one of its voxels took a miss
  };
  std::vector<Column> columns;
  std::vector<octomap::OcTreeKey> misses;  // the voxels seen through, each once
  std::vector<std::uint8_t> support;       // per cell, the known cells of its 3x3 window
  std::vector<std::uint8_t> across;        // per cell, the known cells of its row's three
  // measureColumns' scratch: per cell column (row_*) and per voxel column of one voxel row
  // (acc_*, row_gathered).
  std::vector<float> row_x2, row_top, row_value, row_gathered, acc_max, acc_sum;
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
    void build(const GridGeometry& g, const octomap::OcTree& tree);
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
  /// Hits that take a voxel from clamp_min to clamp_max under the current model.
  int saturatingHits() const;
  /// The raster height of an occupied voxel: its measured mean, else its centre.
  float surfaceHeight(const octomap::OcTreeKey& key) const;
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
  /// Writes the top z key (-1 none) and its height (NaN: looked up) to the raster cells of
  /// a voxel column.
  void writeColumn(octomap::key_type kx, octomap::key_type ky, int top,
                   float height = HeightGrid::kUnknown);
  /// Step 1 of integrateHeights (global_map_columns.cpp): per voxel column of the window
  /// (columns, sized for it), the highest used cell within max_range (max), and the sum and
  /// count of the used cells within 2 clear_margin below it. Used: in [min_z, max_z], not
  /// excluded, and with min_support known cells in its 3x3 window.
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
  /// Grid row r's cells for a pass of measureColumns (0: the highest; 1: near the
  /// highest, row_top): their heights where used, else -inf (pass 0) or NaN (pass 1), and
  /// the pad cell value[cols] the same.
  void judgeRow(const HeightGrid& heights, const MaskGrid* exclude, int r, int pass,
                const MeasureBand& band, float* value) const;
  /// Adds a judged row to the voxel row's columns (acc_*), each column its cells in order.
  void reduceRow(int pass, const float* value);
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
