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
void judgeHighest(const float* h, const float* x2, float y2, float z0, float min_z, float max_z,
                  double max_range2, int cols, float* value) {
  for (int c = 0; c < cols; ++c) {  // bitwise ands, not &&: no branch
    const float z = h[c] - z0;
    const bool in = (h[c] >= min_z) & (h[c] <= max_z) &  // also false for NaN
                    (static_cast<double>(x2[c] + y2 + z * z) <= max_range2);
    value[c] = in ? h[c] : NAN;
  }
}

PREDMAP_SIMD_CLONES
void judgeNear(const float* h, const float* top, float min_z, float max_z, float near_top, int cols,
               float* value) {
  for (int c = 0; c < cols; ++c) {
    const bool in =
        (h[c] >= min_z) & (h[c] <= max_z) & (h[c] >= top[c] - near_top) & (h[c] <= top[c]);
    value[c] = in ? h[c] : NAN;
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

// The highest and lowest per lane; a NaN v (not used) leaves both (std::max(m, NaN) is m).
PREDMAP_SIMD_CLONES
void extremesInto(const float* v, std::size_t n, float* high, float* low) {
  for (std::size_t x = 0; x < n; ++x) {
    high[x] = std::max(high[x], v[x]);
    low[x] = std::min(low[x], v[x]);
  }
}

PREDMAP_SIMD_CLONES
void sumInto(const float* v, std::size_t n, float* sum, int* count) {
  for (std::size_t x = 0; x < n; ++x) {  // each lane its own column: no sum is reordered
    const bool near = v[x] == v[x];      // NaN: not part of the mean
    sum[x] += near ? v[x] : 0.f;
    count[x] += near;
  }
}

}  // namespace

void GlobalMap::Impl::judgeRow(const HeightGrid& heights, const MaskGrid* exclude, int r, int pass,
                               const MeasureBand& band, float* value) const {
  const GridGeometry& g = heights.geometry();
  const int cols = g.cols();
  const float* h = heights.row(r);
  constexpr float none = NAN;
  if (pass == 0) {
    const float y = g.cellCentre(Index(r, 0)).y() - band.origin.y();
    judgeHighest(h, row_x2.data(), y * y, band.origin.z(), band.min_z, band.max_z, band.max_range2,
                 cols, value);
  } else {
    judgeNear(h, row_top.data(), band.min_z, band.max_z, band.near_top, cols, value);
  }
  if (exclude) clearExcluded(exclude->row(r), none, cols, value);
  if (band.min_support > 1)
    clearUnsupported(support.data() + static_cast<std::size_t>(r) * cols, band.min_support, none,
                     cols, value);
  value[cols] = none;  // the pad cell
}

void GlobalMap::Impl::reduceRow(int pass, const float* value) {
  const auto nx = static_cast<std::size_t>(keys.keysX());
  for (int j = 0; j < keys.run_width; ++j) {
    // The j-th cell of every column's run, then one lane per column.
    const int* run = keys.run_cells.data() + static_cast<std::size_t>(j) * nx;
    float* gathered = row_gathered.data();
    for (std::size_t x = 0; x < nx; ++x) gathered[x] = value[run[x]];
    if (pass == 0)
      extremesInto(gathered, nx, acc_max.data(), acc_min.data());
    else
      sumInto(gathered, nx, acc_sum.data(), acc_count.data());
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
  row_x2.resize(n);
  row_top.resize(n);
  row_value.resize(n + 1);  // and the pad cell
  row_gathered.resize(nx);
  acc_max.resize(nx);
  acc_min.resize(nx);
  acc_sum.resize(nx);
  acc_count.resize(nx);
  for (int c = 0; c < cols; ++c) {  // x^2 from the sensor: a cell's centre x is its column's
    const float x = g.cellCentre(Index(0, c)).x() - sensor_origin.x();
    row_x2[static_cast<std::size_t>(c)] = x * x;
  }
  band_ = band;  // for measureBeside
  // Two passes: the column's highest (and lowest) cell, then the mean of the cells near the
  // highest. On a flat surface that is every cell of the column (the mean of the cells in
  // the highest voxel alone would lean up wherever noise straddles a voxel border); at a
  // step, the top side.
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t y = 0; y < ny; ++y) {
      if (w.first_row[y] > w.last_row[y]) continue;  // no grid row in this voxel row
      Column* row_columns = columns.data() + y * nx;
      for (std::size_t x = 0; x < nx; ++x) {
        acc_max[x] = row_columns[x].max;
        acc_min[x] = row_columns[x].min;
        acc_sum[x] = row_columns[x].sum;
        acc_count[x] = row_columns[x].n;
      }
      if (pass == 1)  // each cell's column maximum, from pass 0
        for (std::size_t c = 0; c < n; ++c) row_top[c] = acc_max[w.cell_column[c]];
      for (int r = w.first_row[y]; r <= w.last_row[y]; ++r) {
        judgeRow(heights, exclude, r, pass, band, row_value.data());
        reduceRow(pass, row_value.data());
      }
      for (std::size_t x = 0; x < nx; ++x) {
        row_columns[x].max = acc_max[x];
        row_columns[x].min = acc_min[x];
        row_columns[x].sum = acc_sum[x];
        row_columns[x].n = acc_count[x];
      }
    }
}

GlobalMap::Impl::Beside GlobalMap::Impl::measureBeside(const HeightGrid& heights,
                                                       const MaskGrid* exclude, int x, int y,
                                                       const Column& col) const {
  const GridGeometry& g = heights.geometry();
  const MeasureBand& band = band_;
  const auto ux = static_cast<std::size_t>(x), uy = static_cast<std::size_t>(y);
  Beside b;
  // The cells as judgeRow and the two passes take them, in row-major order.
  for (int r = keys.first_row[uy]; r <= keys.last_row[uy]; ++r) {
    const float dy = g.cellCentre(Index(r, 0)).y() - band.origin.y();
    for (int c = keys.first_col[ux]; c <= keys.last_col[ux]; ++c) {
      const float h = heights(r, c);
      const std::size_t i = static_cast<std::size_t>(r) * g.cols() + c;
      const std::uint64_t cells =
          keys.col_area[static_cast<std::size_t>(c)] & keys.row_area[static_cast<std::size_t>(r)];
      const bool excluded = exclude && exclude->data().data()[i];
      if (std::isnan(h)) {
        if (!excluded && inShadowOf(heights, r, c, col.max)) b.shadow_cells |= cells;
        continue;
      }
      if (!(h >= band.min_z && h <= band.max_z) || excluded ||
          (band.min_support > 1 && support[i] < band.min_support))
        continue;
      if (h >= col.max - band.near_top) {
        if (h <= col.max) b.near_cells |= cells;
        continue;
      }
      const float dx = g.cellCentre(Index(0, c)).x() - band.origin.x(), dz = h - band.origin.z();
      if (!(static_cast<double>(dx * dx + dy * dy + dz * dz) <= band.max_range2)) continue;
      b.below_cells |= cells;
      if (h <= col.min + band.near_top) {  // the lower surface, not a face between the two
        b.below_sum += h;
        ++b.below_n;
      }
    }
  }
  return b;
}

namespace {
// The height of the first known cell of heights from p along step, within reach steps; NaN
// if none, or the walk leaves the grid first.
float firstKnownAlong(const HeightGrid& heights, const Position& p, const Eigen::Vector2f& step,
                      int reach) {
  for (int s = 1; s <= reach; ++s) {
    Index i;
    if (!heights.geometry().index(p + static_cast<float>(s) * step, i)) break;
    if (!std::isnan(heights(i))) return heights(i);
  }
  return HeightGrid::kUnknown;
}
}  // namespace

bool GlobalMap::Impl::inShadowOf(const HeightGrid& heights, int r, int c, float top) const {
  const GridGeometry& g = heights.geometry();
  const Position p = g.cellCentre(Index(r, c));
  const Eigen::Vector2f to(band_.origin.x() - p.x(), band_.origin.y() - p.y());
  const float d = to.norm();
  if (!(d > g.resolution())) return false;
  const Eigen::Vector2f step = to * (g.resolution() / d);
  const float level = top - band_.near_top;
  // The first known cell toward the sensor is at the top's height: it hides this one; and
  // the first known cell beyond it lies lower: the floor where the rays over the top come
  // down. (None beyond: the view's border, or the grid's. One as high: a gap between the
  // rows of a surface that goes on.) NaN fails both comparisons.
  return firstKnownAlong(heights, p, step, kShadowReach) >= level &&
         firstKnownAlong(heights, p, -step, kFloorReach) < level;
}

}  // namespace predmap
