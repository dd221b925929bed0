// GlobalMap::Impl::measureColumns, step 1 of integrateHeights: per voxel column of the
// window, its highest measured cell and the mean of the cells near it (the column's hit).
//
// A cell-by-cell loop that updated its voxel column in memory cost 0.12-0.23 ms of an
// integration (BM_GlobalMapUpdate/5; the demo's frames): two passes over 40 000 cells, each
// cell's update waiting for the previous one's store to the same column, a branch per cell. Here
// each grid row is judged in plain loops without branches, gathered into one array per position
// within a voxel column's run of cells (a column's cells in one row are consecutive:
// WindowKeys::run_cells), and those arrays are reduced into all of a voxel row's columns
// at once, one SIMD lane per column. Every column still adds its cells in row-major order, the
// order of the cell-by-cell loop, so its float sum is the same to the bit (the padding adds +0: the
// sum is never -0).
#include "global_map_impl.h"

#include <predmap/common/simd.h>

#include <algorithm>
#include <cmath>

namespace predmap {

namespace {

// The per-column accumulators of measureColumns' second pass (one lane per column).
struct ColumnSums {
  float* __restrict sum;
  int* __restrict count;
  std::uint64_t* __restrict near_cells;
  float* __restrict below_sum;
  int* __restrict below_count;
  std::uint64_t* __restrict below_cells;
};

// Per cell, how many cells of its 3x3 window (itself included, none beyond the border) are
// known: each row's known flags (padded by a zero either side) summed across in threes,
// then three rows of those sums added; plain loops over contiguous bytes, which vectorize.
void countSupport(const HeightGrid& heights, std::vector<std::uint8_t>& support,
                  std::vector<std::uint8_t>& across) {
  const int rows = heights.rows(), cols = heights.cols();
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  support.assign(n, 0);
  across.resize(n + cols + 2);          // each row's sums, then one row's padded flags
  std::uint8_t* k = across.data() + n;  // k[c + 1]: whether column c is known
  k[0] = k[cols + 1] = 0;
  for (int r = 0; r < rows; ++r) {
    const float* h = heights.row(r);
    for (int c = 0; c < cols; ++c) k[c + 1] = h[c] == h[c];
    std::uint8_t* a = across.data() + static_cast<std::size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) a[c] = static_cast<std::uint8_t>(k[c] + k[c + 1] + k[c + 2]);
  }
  for (int r = 0; r < rows; ++r) {
    std::uint8_t* s = support.data() + static_cast<std::size_t>(r) * cols;
    for (int dr = -1; dr <= 1; ++dr) {
      if (r + dr < 0 || r + dr >= rows) continue;
      const std::uint8_t* a = across.data() + static_cast<std::size_t>(r + dr) * cols;
      for (int c = 0; c < cols; ++c) s[c] = static_cast<std::uint8_t>(s[c] + a[c]);
    }
  }
}

// The row kernels, compiled for SSE2, AVX2 and AVX-512 (PREDMAP_SIMD_CLONES; this file is
// compiled with -ffp-contract=off, so that no clone fuses the range's sum of squares into an
// FMA that would round differently from the others). Element-wise, so every clone gives
// the same values.
PREDMAP_SIMD_CLONES
// The used cells in range: their heights in value and, negated, in negated (the column's
// lowest as a maximum); -inf for the rest.
PREDMAP_SIMD_CLONES
void judgeHighest(const float* h, const float* x2, float y2, float z0, float min_z, float max_z,
                  double max_range2, int cols, float* value, float* negated) {
  for (int c = 0; c < cols; ++c) {  // bitwise ands, not &&: no branch
    const float z = h[c] - z0;
    const bool in = (h[c] >= min_z) & (h[c] <= max_z) &  // also false for NaN
                    (static_cast<double>(x2[c] + y2 + z * z) <= max_range2);
    value[c] = in ? h[c] : -INFINITY;
    negated[c] = in ? -h[c] : -INFINITY;
  }
}

// A cell near its column's top keeps its height in value (NaN for the rest); one below
// those, its height in below if near the column's lowest (bottom), else -inf (NaN for
// the rest): a face between the two surfaces is not the floor beside it.
PREDMAP_SIMD_CLONES
void judgeNear(const float* h, const float* top, const float* bottom, float min_z, float max_z,
               float near, int cols, float* value, float* below) {
  for (int c = 0; c < cols; ++c) {
    const bool band = (h[c] >= min_z) & (h[c] <= max_z), low = h[c] < top[c] - near;
    value[c] = band & !low & (h[c] <= top[c]) ? h[c] : NAN;
    below[c] = band & low ? (h[c] <= bottom[c] + near ? h[c] : -INFINITY) : NAN;
  }
}

PREDMAP_SIMD_CLONES
void clearExcluded(const std::uint8_t* exclude, float none, int cols, float* value) {
  for (int c = 0; c < cols; ++c) value[c] = exclude[c] ? none : value[c];
}

PREDMAP_SIMD_CLONES
void clearUnsupported(const std::uint8_t* support, std::uint8_t min_support, float none, int cols,
                      float* value) {
  for (int c = 0; c < cols; ++c) value[c] = support[c] < min_support ? none : value[c];
}

PREDMAP_SIMD_CLONES
void maxInto(const float* v, std::size_t n, float* m) {
  for (std::size_t x = 0; x < n; ++x) m[x] = std::max(m[x], v[x]);
}

// Lane x's cell: near its column's top (v[x], NaN if not) or below it (below[x]: a height
// near the column's lowest, -inf above that, NaN if not below), with the sub-cells
// area[x] & row_area (Surface::beside).
PREDMAP_SIMD_CLONES
void sumInto(const float* v, const float* below, const std::uint64_t* area, std::uint64_t row_area,
             std::size_t n, ColumnSums sums) {
  for (std::size_t x = 0; x < n; ++x) {  // each lane its own column: no sum is reordered
    const bool near = v[x] == v[x], low = below[x] == below[x], lowest = below[x] > -INFINITY;
    const std::uint64_t cells = area[x] & row_area;
    sums.sum[x] += near ? v[x] : 0.f;
    sums.count[x] += near;
    sums.near_cells[x] |= near ? cells : 0;
    sums.below_sum[x] += lowest ? below[x] : 0.f;
    sums.below_count[x] += lowest;
    sums.below_cells[x] |= low ? cells : 0;
  }
}

}  // namespace

void GlobalMap::Impl::judgeRow(const HeightGrid& heights, const MaskGrid* exclude, int r, int pass,
                               const MeasureBand& band, float* value, float* below) const {
  const GridGeometry& g = heights.geometry();
  const int cols = g.cols();
  const float* h = heights.row(r);
  const float none = pass == 0 ? -INFINITY : NAN;
  if (pass == 0) {
    const float y = g.cellCentre(Index(r, 0)).y() - band.origin.y();
    judgeHighest(h, row_x2.data(), y * y, band.origin.z(), band.min_z, band.max_z, band.max_range2,
                 cols, value, below);
  } else {
    judgeNear(h, row_top.data(), row_bottom.data(), band.min_z, band.max_z, band.near_top, cols,
              value, below);
  }
  for (float* out : {value, below}) {
    if (exclude) clearExcluded(exclude->row(r), none, cols, out);
    if (band.min_support > 1)
      clearUnsupported(support.data() + static_cast<std::size_t>(r) * cols, band.min_support, none,
                       cols, out);
    out[cols] = none;  // the pad cell
  }
}

void GlobalMap::Impl::reduceRow(int pass, int r, const float* value, const float* below) {
  const auto nx = static_cast<std::size_t>(keys.keysX());
  const ColumnSums sums{acc_sum.data(),       acc_count.data(),       acc_near.data(),
                        acc_below_sum.data(), acc_below_count.data(), acc_below.data()};
  for (int j = 0; j < keys.run_width; ++j) {
    // The j-th cell of every column's run, then one lane per column.
    const std::size_t slot = static_cast<std::size_t>(j) * nx;
    const int* run = keys.run_cells.data() + slot;
    float *gathered = row_gathered.data(), *gathered_below = row_gathered_below.data();
    for (std::size_t x = 0; x < nx; ++x) gathered[x] = value[run[x]];
    for (std::size_t x = 0; x < nx; ++x) gathered_below[x] = below[run[x]];
    if (pass == 0) {
      maxInto(gathered, nx, acc_max.data());
      maxInto(gathered_below, nx, acc_negated_min.data());
      continue;
    }
    sumInto(gathered, gathered_below, keys.run_area.data() + slot,
            keys.row_area[static_cast<std::size_t>(r)], nx, sums);
  }
}

void GlobalMap::Impl::loadAccumulators(const Column* row_columns, std::size_t nx) {
  for (std::size_t x = 0; x < nx; ++x) {
    const Column& col = row_columns[x];
    acc_max[x] = col.max, acc_negated_min[x] = col.negated_min;
    acc_sum[x] = col.sum, acc_count[x] = col.n, acc_near[x] = col.near_cells;
    acc_below_sum[x] = col.below_sum, acc_below_count[x] = col.below_n;
    acc_below[x] = col.below_cells;
  }
}

void GlobalMap::Impl::storeAccumulators(Column* row_columns, std::size_t nx) const {
  for (std::size_t x = 0; x < nx; ++x) {
    Column& col = row_columns[x];
    col.max = acc_max[x], col.negated_min = acc_negated_min[x];
    col.sum = acc_sum[x], col.n = acc_count[x], col.near_cells = acc_near[x];
    col.below_sum = acc_below_sum[x], col.below_n = acc_below_count[x];
    col.below_cells = acc_below[x];
  }
}

void GlobalMap::Impl::measureColumns(const HeightGrid& heights, const MaskGrid* exclude,
                                     const Eigen::Vector3f& sensor_origin, float min_z, float max_z,
                                     const Integration& params) {
  const GridGeometry& g = heights.geometry();
  const WindowKeys& w = keys;
  const auto nx = static_cast<std::size_t>(w.keysX()), ny = static_cast<std::size_t>(w.keysY());
  const int cols = g.cols();
  MeasureBand band;
  band.origin = sensor_origin;
  band.min_z = min_z, band.max_z = max_z;
  band.max_range2 = params.max_range > 0 ? params.max_range * params.max_range
                                         : std::numeric_limits<double>::infinity();
  band.near_top = 2.f * params.clear_margin;
  band.min_support = static_cast<std::uint8_t>(std::max(0, params.min_support));
  if (params.min_support > 1) countSupport(heights, support, across);
  const auto n = static_cast<std::size_t>(cols);
  for (auto* v : {&row_x2, &row_top, &row_bottom}) v->resize(n);
  row_value.resize(n + 1);  // and the pad cell
  row_below.resize(n + 1);
  for (auto* v :
       {&row_gathered, &row_gathered_below, &acc_max, &acc_negated_min, &acc_sum, &acc_below_sum})
    v->resize(nx);
  acc_count.resize(nx);
  acc_below_count.resize(nx);
  acc_near.resize(nx);
  acc_below.resize(nx);
  for (int c = 0; c < cols; ++c) {  // x^2 from the sensor: a cell's centre x is its column's
    const float x = g.cellCentre(Index(0, c)).x() - sensor_origin.x();
    row_x2[static_cast<std::size_t>(c)] = x * x;
  }
  // Two passes: the column's highest (and lowest) cell, then the mean of the cells near it
  // (and of those near the lowest, below it: Surface::below_z). On a flat surface that is
  // every cell of the column (the mean of the cells in the highest voxel alone would lean
  // up wherever noise straddles a voxel border); at a step, the top side.
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t y = 0; y < ny; ++y) {
      if (w.first_row[y] > w.last_row[y]) continue;  // no grid row in this voxel row
      Column* row_columns = columns.data() + y * nx;
      loadAccumulators(row_columns, nx);
      if (pass == 1)  // each cell's column maximum and minimum, from pass 0
        for (std::size_t c = 0; c < n; ++c) {
          row_top[c] = acc_max[w.cell_column[c]];
          row_bottom[c] = -acc_negated_min[w.cell_column[c]];
        }
      for (int r = w.first_row[y]; r <= w.last_row[y]; ++r) {
        judgeRow(heights, exclude, r, pass, band, row_value.data(), row_below.data());
        reduceRow(pass, r, row_value.data(), row_below.data());
      }
      storeAccumulators(row_columns, nx);
    }
}

}  // namespace predmap
