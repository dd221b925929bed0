// GlobalMap's height raster: computed for a window, shifted with a window that moves by
// whole cells (only the strips it enters are computed), and kept current column by column.
#include "global_map_impl.h"

#include <algorithm>
#include <cmath>

namespace predmap {

namespace {
// A z key from a height, clamped to the key range (the band may be infinite).
int clampedKey(double k) { return static_cast<int>(std::clamp(k, 0.0, 65535.0)); }
}  // namespace

bool GlobalMap::Impl::rasterMatches(const GridGeometry& window, float min_z, float max_z) const {
  return raster_valid && raster.geometry() == window && raster.size() == window.size() &&
         raster_min_z == min_z && raster_max_z == max_z;
}

int GlobalMap::Impl::bandTopKey() const {
  return clampedKey(std::floor(raster_max_z / tree.getResolution() - 0.5) + 32768.0);
}

int GlobalMap::Impl::bandBottomKey() const {
  return clampedKey(std::ceil(raster_min_z / tree.getResolution() - 0.5) + 32768.0);
}

void GlobalMap::Impl::computeRaster(const GridGeometry& g, float min_z, float max_z) {
  Index by;
  if (raster_valid && raster_min_z == min_z && raster_max_z == max_z &&
      raster.geometry().wholeCellOffset(g, by) && std::abs(by.row) < g.rows() &&
      std::abs(by.col) < g.cols()) {
    shiftRaster(g, by);
    return;
  }
  raster.reset(g, HeightGrid::kUnknown);
  top_key.assign(g.size(), -1);
  keys.build(g, tree);
  raster_min_z = min_z;
  raster_max_z = max_z;
  raster_valid = true;
  computeCells(CellRange{0, g.rows() - 1, 0, g.cols() - 1});
}

void GlobalMap::Impl::shiftRaster(const GridGeometry& g, const Index& by) {
  // New cell (r, c) is old cell (r + by.row, c + by.col). Its value carries over where both
  // lie in the same voxel column (always, but for float rounding of a centre on a voxel
  // border); every other row and column is computed from the tree.
  std::swap(keys, old_keys);
  keys.build(g, tree);
  shifted.reset(g, HeightGrid::kUnknown);
  shifted_top.assign(g.size(), -1);
  bad_rows.assign(static_cast<std::size_t>(g.rows()), 1);
  bad_cols.assign(static_cast<std::size_t>(g.cols()), 1);
  for (int r = 0; r < g.rows(); ++r) {
    const int o = r + by.row;
    bad_rows[r] = !(o >= 0 && o < g.rows() && old_keys.row_key[o] == keys.row_key[r]);
  }
  for (int c = 0; c < g.cols(); ++c) {
    const int o = c + by.col;
    bad_cols[c] = !(o >= 0 && o < g.cols() && old_keys.col_key[o] == keys.col_key[c]);
  }
  for (int r = 0; r < g.rows(); ++r) {
    if (bad_rows[r]) continue;
    const std::size_t from = static_cast<std::size_t>(r + by.row) * g.cols() + by.col,
                      to = static_cast<std::size_t>(r) * g.cols();
    for (int c = 0; c < g.cols(); ++c) {
      if (bad_cols[c]) continue;
      shifted.data().data()[to + c] = raster.data().data()[from + c];
      shifted_top[to + c] = top_key[from + c];
    }
  }
  raster.swap(shifted);
  top_key.swap(shifted_top);
  // The entered strips (and any rows or columns whose voxel column changed), run by run.
  const auto runs = [](const std::vector<char>& bad, auto&& compute) {
    const int n = static_cast<int>(bad.size());
    for (int i = 0; i < n;) {
      if (!bad[i]) {
        ++i;
        continue;
      }
      int j = i;
      while (j + 1 < n && bad[j + 1]) ++j;
      compute(i, j);
      i = j + 1;
    }
  };
  runs(bad_rows, [&](int r0, int r1) { computeCells(CellRange{r0, r1, 0, g.cols() - 1}); });
  runs(bad_cols, [&](int c0, int c1) { computeCells(CellRange{0, g.rows() - 1, c0, c1}); });
}

void GlobalMap::Impl::computeCells(const CellRange& cells) {
  const GridGeometry& g = raster.geometry();
  for (int r = cells.r0; r <= cells.r1; ++r) {
    std::fill(raster.row(r) + cells.c0, raster.row(r) + cells.c1 + 1, HeightGrid::kUnknown);
    std::fill(top_key.begin() + static_cast<std::ptrdiff_t>(r) * g.cols() + cells.c0,
              top_key.begin() + static_cast<std::ptrdiff_t>(r) * g.cols() + cells.c1 + 1, -1);
  }
  if (tree.size() == 0 || cells.empty()) return;
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  const float res_cell = g.resolution();
  const Position lo =
      g.origin() + res_cell * Position(static_cast<float>(cells.c0), static_cast<float>(cells.r0));
  const Position hi = g.origin() + res_cell * Position(static_cast<float>(cells.c1 + 1),
                                                       static_cast<float>(cells.r1 + 1));
  const double bx0 = std::max<double>(x0, lo.x()), by0 = std::max<double>(y0, lo.y());
  const double bx1 = std::min<double>(x1, hi.x()), by1 = std::min<double>(y1, hi.y());
  const double bz0 = std::max<double>(z0, raster_min_z), bz1 = std::min<double>(z1, raster_max_z);
  if (!(bx0 < bx1 && by0 < by1 && bz0 <= bz1)) return;
  const double res = tree.getResolution();
  const int band_top = bandTopKey(), band_bottom = bandBottomKey();
  for (auto it = tree.begin_leafs_bbx(octomap::point3d(bx0, by0, bz0),
                                      octomap::point3d(bx1, by1, bz1)),
            end = tree.end_leafs_bbx();
       it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    // A leaf larger than a voxel (pruned) covers a block of voxels; its top voxel (within
    // the band) is the top of each of its columns.
    const double inner = 0.5 * (it.getSize() - res);  // leaf centre to its outer voxels' centres
    const int kz = std::min<int>(tree.coordToKey(it.getZ() + inner), band_top);
    if (kz < band_bottom ||
        tree.keyToCoord(static_cast<octomap::key_type>(kz)) < it.getZ() - inner - 1e-9)
      continue;
    const CellRange leaf =
        keys.cells(tree.coordToKey(it.getX() - inner), tree.coordToKey(it.getX() + inner),
                   tree.coordToKey(it.getY() - inner), tree.coordToKey(it.getY() + inner));
    // A pruned leaf (a block of voxels) holds no measured entries of its own: its height
    // covers its columns whole.
    const bool pruned = it.getSize() > 1.5 * res;
    for (int r = std::max(leaf.r0, cells.r0); r <= std::min(leaf.r1, cells.r1); ++r)
      for (int c = std::max(leaf.c0, cells.c0); c <= std::min(leaf.c1, cells.c1); ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * g.cols() + c;
        if (top_key[i] >= kz) continue;
        top_key[i] = kz;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(keys.col_key[c]),
                                     static_cast<octomap::key_type>(keys.row_key[r]),
                                     static_cast<octomap::key_type>(kz));
        raster.data().data()[i] = rasterHeight(pruned ? nullptr : surface.find(key), key, r, c);
      }
  }
}

void GlobalMap::Impl::WindowKeys::build(const GridGeometry& g, const octomap::OcTree& tree) {
  col_key.resize(static_cast<std::size_t>(g.cols()));
  row_key.resize(static_cast<std::size_t>(g.rows()));
  // A cell centre on a voxel border (2 cm cells, 5 cm voxels: every fifth) belongs to the
  // upper voxel, whichever way float rounding put it: the slack (a thousandth of a voxel)
  // keeps the assignment the same for every window moved by whole cells, so that a
  // shifted raster equals a full recomputation without recomputing those columns.
  const double inv = 1.0 / tree.getResolution();
  const auto key = [inv](float coordinate) {
    return clampedKey(std::floor(static_cast<double>(coordinate) * inv + 1e-3) + 32768.0);
  };
  for (int c = 0; c < g.cols(); ++c) col_key[c] = key(g.cellCentre(Index(0, c)).x());
  for (int r = 0; r < g.rows(); ++r) row_key[r] = key(g.cellCentre(Index(r, 0)).y());
  key_x0 = col_key.front();
  key_y0 = row_key.front();
  const auto invert = [](const std::vector<int>& key, int key0, std::vector<int>& first,
                         std::vector<int>& last) {
    const int span = key.back() - key0 + 1;
    const auto n = static_cast<std::size_t>(span);
    first.assign(n, 0);
    last.assign(n, -1);
    for (int i = static_cast<int>(key.size()) - 1; i >= 0; --i)
      first[static_cast<std::size_t>(key[i] - key0)] = i;
    for (int i = 0; i < static_cast<int>(key.size()); ++i)
      last[static_cast<std::size_t>(key[i] - key0)] = i;
  };
  invert(col_key, key_x0, first_col, last_col);
  invert(row_key, key_y0, first_row, last_row);
  // Each voxel column's cells in a grid row, padded to the longest run with the pad cell
  // cols, so that measureColumns reduces every column over the same number of cells.
  const auto nx = first_col.size();
  run_width = 1;
  for (std::size_t x = 0; x < nx; ++x)
    run_width = std::max(run_width, last_col[x] - first_col[x] + 1);
  run_cells.resize(nx * static_cast<std::size_t>(run_width));
  for (int j = 0; j < run_width; ++j)
    for (std::size_t x = 0; x < nx; ++x) {
      const int c = first_col[x] + j;
      run_cells[static_cast<std::size_t>(j) * nx + x] = c <= last_col[x] ? c : g.cols();
    }
  cell_column.resize(col_key.size());
  for (std::size_t c = 0; c < col_key.size(); ++c) cell_column[c] = col_key[c] - key_x0;
  buildSubCellBits(g, tree.getResolution());
}

void GlobalMap::Impl::WindowKeys::buildSubCellBits(const GridGeometry& g, double res) {
  // Sub-cell i of a voxel spans [i, i + 1) res / 8 from its low border, (key - 32768) res.
  const double sub = res / 8.0, half = 0.5 * g.resolution();
  const auto bits = [&](double centre, int key, std::uint64_t& area, std::uint64_t& at) {
    const double x = centre - (key - 32768) * res;  // within the voxel (a hair below 0 on
                                                    // a border: WindowKeys' slack)
    unsigned a = 0;
    for (int i = 0; i < 8; ++i) a |= (i * sub < x + half && (i + 1) * sub > x - half) << i;
    area = a;
    at = 1u << std::clamp(static_cast<int>(std::floor(x / sub)), 0, 7);
  };
  constexpr std::uint64_t kEveryByte = 0x0101010101010101ull;
  const auto rowBytes = [](std::uint64_t m) {  // bit i -> byte i all ones
    std::uint64_t out = 0;
    for (int i = 0; i < 8; ++i) out |= ((m >> i) & 1u) * (std::uint64_t{0xff} << (8 * i));
    return out;
  };
  const auto nc = col_key.size(), nr = row_key.size();
  col_area.resize(nc), col_centre.resize(nc), row_area.resize(nr), row_centre.resize(nr);
  for (std::size_t c = 0; c < nc; ++c) {
    bits(g.cellCentre(Index(0, static_cast<int>(c))).x(), col_key[c], col_area[c], col_centre[c]);
    col_area[c] *= kEveryByte, col_centre[c] *= kEveryByte;
  }
  for (std::size_t r = 0; r < nr; ++r) {
    bits(g.cellCentre(Index(static_cast<int>(r), 0)).y(), row_key[r], row_area[r], row_centre[r]);
    row_area[r] = rowBytes(row_area[r]), row_centre[r] = rowBytes(row_centre[r]);
  }
}

GlobalMap::Impl::CellRange GlobalMap::Impl::WindowKeys::cells(int kx0, int kx1, int ky0,
                                                              int ky1) const {
  kx0 = std::max(kx0 - key_x0, 0), kx1 = std::min(kx1 - key_x0, keysX() - 1);
  ky0 = std::max(ky0 - key_y0, 0), ky1 = std::min(ky1 - key_y0, keysY() - 1);
  if (kx0 > kx1 || ky0 > ky1) return CellRange();
  return CellRange{
      first_row[static_cast<std::size_t>(ky0)], last_row[static_cast<std::size_t>(ky1)],
      first_col[static_cast<std::size_t>(kx0)], last_col[static_cast<std::size_t>(kx1)]};
}

void GlobalMap::Impl::updateColumn(octomap::key_type kx, octomap::key_type ky, int hit_top) {
  const CellRange cells = keys.cells(kx, kx, ky, ky);
  if (cells.empty()) return;
  const int from =
      std::max(top_key[static_cast<std::size_t>(cells.r0) * raster.cols() + cells.c0], hit_top);
  if (from < 0) return;  // nothing was occupied and nothing was hit
  int top = -1;
  const int bottom = bandBottomKey();
  for (int kz = std::min(from, bandTopKey()); kz >= bottom; --kz) {
    const octomap::OcTreeNode* node =
        tree.search(octomap::OcTreeKey(kx, ky, static_cast<octomap::key_type>(kz)));
    if (node && tree.isNodeOccupied(node)) {
      top = kz;
      break;
    }
  }
  writeColumn(kx, ky, top);
}

void GlobalMap::Impl::writeColumn(octomap::key_type kx, octomap::key_type ky, int top,
                                  const Surface* s) {
  const CellRange cells = keys.cells(kx, kx, ky, ky);
  const octomap::OcTreeKey key(kx, ky, static_cast<octomap::key_type>(std::max(top, 0)));
  if (top >= 0 && !s) s = surface.find(key);
  const float h = top < 0 ? HeightGrid::kUnknown
                  : s     ? s->z
                          : static_cast<float>(tree.keyToCoord(key[2]));
  for (int r = cells.r0; r <= cells.r1; ++r)
    for (int c = cells.c0; c <= cells.c1; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * raster.cols() + c;
      top_key[i] = top;
      raster.data().data()[i] = h;
    }
  if (top < 0 || !s || !(s->beside | s->unseen)) return;
  // An edge voxel (a few percent of the columns): the cells measured below it, and those
  // no measurement reached.
  for (int r = cells.r0; r <= cells.r1; ++r)
    for (int c = cells.c0; c <= cells.c1; ++c)
      if (keys.inSubCells(s->beside | s->unseen, r, c))
        raster.data().data()[static_cast<std::size_t>(r) * raster.cols() + c] =
            rasterHeight(s, key, r, c);
}

float GlobalMap::Impl::rasterHeight(const Surface* s, const octomap::OcTreeKey& key, int r,
                                    int c) const {
  if (!s) return static_cast<float>(tree.keyToCoord(key[2]));
  if (keys.inSubCells(s->unseen, r, c)) return HeightGrid::kUnknown;
  return keys.inSubCells(s->beside, r, c) ? s->below_z : s->z;
}

}  // namespace predmap
