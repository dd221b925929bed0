// GlobalMap::integrateHeights: the online update of the map from the pipeline's height
// grids. OctoMap's insertPointCloud visits every voxel of every ray and costs 20-100 ms per
// frame at 5 cm (BM_OctomapInsertCloud; 1 400 to 300 000 rays); walking every ray only below
// the raster's highest top still cost 3.5 ms. The raster says where a ray can meet an
// occupied voxel: only in a column whose map top lies above what the frame measured there.
// So only those voxels are tested, each with the ray from the sensor through it: if the ray
// goes on to end on a measured surface behind the voxel, the sensor saw through it (a miss).
#include "global_map_impl.h"

#include <predmap/common/error.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace predmap {

namespace {

constexpr int kKeyOffset = 32768;  // OcTree's tree_max_val for 16 levels

}  // namespace

GlobalMap::IntegrationStats GlobalMap::integrateHeights(const HeightGrid& heights,
                                                        const MaskGrid* exclude,
                                                        const Eigen::Vector3f& sensor_origin,
                                                        float min_z, float max_z,
                                                        const Integration& params) {
  if (!sensor_origin.allFinite())
    throw Error("GlobalMap::integrateHeights: the sensor origin is not finite");
  if (heights.size() == 0) throw Error("GlobalMap::integrateHeights: the height grid has no cells");
  if (exclude && (exclude->geometry() != heights.geometry() || exclude->size() != heights.size()))
    throw Error(
        "GlobalMap::integrateHeights: the exclude mask's geometry is not the height grid's");
  if (!std::isfinite(min_z) || !std::isfinite(max_z) || !(min_z < max_z) ||
      (static_cast<double>(max_z) - min_z) / resolution() > 4096.0) {
    std::ostringstream s;
    s << "GlobalMap::integrateHeights: the band [" << min_z << ", " << max_z
      << "] m must be finite, non-empty and at most 4096 voxels high";
    throw Error(s.str());
  }
  if (!(params.clear_margin >= 0.f) || !std::isfinite(params.clear_margin))
    detail::throwInvalid("GlobalMap::integrateHeights", "clear_margin", params.clear_margin,
                         "must be finite and >= 0");
  if (params.min_support < 0 || params.min_support > 9)
    detail::throwInvalid("GlobalMap::integrateHeights", "min_support", params.min_support,
                         "must be in 0..9");
  heightRaster(heights.geometry(), min_z, max_z);  // the cache for this window and band
  Impl& m = *impl_;
  octomap::OcTree& tree = m.tree;
  const GridGeometry& g = heights.geometry();
  const double res = tree.getResolution();
  IntegrationStats stats;

  // 1. One hit per voxel column: the voxel of the mean of the cells near its highest one.
  octomap::OcTreeKey k0, k1;
  const Position p0 = g.cellCentre(Index(0, 0)),
                 p1 = g.cellCentre(Index(g.rows() - 1, g.cols() - 1));
  if (!tree.coordToKeyChecked(p0.x(), p0.y(), min_z, k0) ||
      !tree.coordToKeyChecked(p1.x(), p1.y(), max_z, k1))
    throw Error(
        "GlobalMap::integrateHeights: the grid or the band lies outside the map's key range");
  const Impl::WindowKeys& w = m.keys;  // built with the raster above
  const int nx = w.keysX(), ny = w.keysY();
  k0[0] = static_cast<octomap::key_type>(w.key_x0);
  k0[1] = static_cast<octomap::key_type>(w.key_y0);
  m.columns.assign(static_cast<std::size_t>(nx) * ny, Impl::Column());
  m.measureColumns(heights, exclude, sensor_origin, min_z, max_z, params);
  for (Impl::Column& col : m.columns)
    if (col.n > 0) col.top = tree.coordToKey(static_cast<double>(col.sum / col.n));

  // 2. The occupied voxels above a column's measurement that the sensor saw through.
  m.misses.clear();
  const Eigen::Vector3d o = sensor_origin.cast<double>();
  const int bottom_key = m.bandBottomKey();
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const Impl::Column& col = m.columns[static_cast<std::size_t>(y) * nx + x];
      if (col.n == 0) continue;
      ++stats.columns;
      const int kx = k0[0] + x, ky = k0[1] + y;
      const int top = m.windowTop(kx, ky);
      const double measured = col.sum / col.n;
      for (int kz = top; kz >= bottom_key; --kz) {
        if ((kz - kKeyOffset) * res <= measured + params.clear_margin) break;  // at the surface
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(kx),
                                     static_cast<octomap::key_type>(ky),
                                     static_cast<octomap::key_type>(kz));
        const octomap::OcTreeNode* node = tree.search(key);
        if (!node || !tree.isNodeOccupied(node)) continue;
        const Eigen::Vector3d centre(tree.keyToCoord(key[0]), tree.keyToCoord(key[1]),
                                     tree.keyToCoord(key[2]));
        if (m.seenThrough(heights, o, centre, res)) m.misses.push_back(key);
      }
    }

  // 3. Misses, then hits (a column's own hit voxel is not cleared). Step 2 tests each voxel
  // once, so each takes at most one miss per integration, as in OctoMap's discretized
  // insertion. Lazy updates: no pruning, so a steady map allocates nothing.
  for (const octomap::OcTreeKey& key : m.misses) {
    Impl::Column& col = m.columns[static_cast<std::size_t>(key[1] - k0[1]) * nx + (key[0] - k0[0])];
    if (col.top == key[2]) continue;
    const octomap::OcTreeNode* node = tree.updateNode(key, false, true);
    ++stats.cleared;
    col.missed = true;
    if (node && !tree.isNodeOccupied(node)) {
      ++stats.freed;
      m.surface.erase(key);
    } else if (Impl::Surface* s = m.surface.find(key)) {
      s->hits = 0;
    }
  }

  // 4. Hits, and the raster over these columns only: a column that took a miss is searched
  // again; otherwise its top can only rise to the hit or keep its voxel with a new mean.
  const int saturating = m.saturatingHits();
  constexpr int kAhead = 8;  // columns: the table's lookups are cache misses, asked for early
  const int count = nx * ny;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int i = y * nx + x, ahead = i + kAhead;
      if (ahead < count) {
        const Impl::Column& next = m.columns[static_cast<std::size_t>(ahead)];
        if (next.n > 0)
          m.surface.prefetch(octomap::OcTreeKey(static_cast<octomap::key_type>(k0[0] + ahead % nx),
                                                static_cast<octomap::key_type>(k0[1] + ahead / nx),
                                                static_cast<octomap::key_type>(next.top)));
      }
      const Impl::Column& col = m.columns[static_cast<std::size_t>(i)];
      if (col.n == 0) continue;
      const auto kx = static_cast<octomap::key_type>(k0[0] + x),
                 ky = static_cast<octomap::key_type>(k0[1] + y);
      const octomap::OcTreeKey key(kx, ky, static_cast<octomap::key_type>(col.top));
      Impl::Surface& s = m.addSurfaceSample(key, col.sum / col.n);
      // A column that spans an edge, a voxel's first measurement that leaves cells of its
      // column unused (a shadow, the view's border), or a voxel that knows cells below it or
      // cells not reached: which cells are which (Surface::beside, unseen), cell by cell.
      if (col.min < col.max - 2.f * params.clear_margin ||
          (s.n == 1 && col.n < m.keys.cellCount(x, y)) || (s.beside | s.unseen) != 0) {
        m.addBeside(s, m.measureBeside(heights, exclude, x, y, col));
      }
      bool occupied = true;  // a saturated voxel: the hit changes nothing in the tree
      if (s.hits < saturating) {
        const octomap::OcTreeNode* node = tree.updateNode(key, true, true);
        occupied = node && tree.isNodeOccupied(node);
        ++s.hits;
      }
      const int top = m.windowTop(kx, ky);
      if (col.missed)
        m.updateColumn(kx, ky, col.top);
      else if (col.top == top || (col.top > top && occupied))
        m.writeColumn(kx, ky, col.top, &s);
    }
  ++m.revision;
  return stats;
}

int GlobalMap::Impl::windowTop(int kx, int ky) const {
  const int lx = kx - keys.key_x0, ly = ky - keys.key_y0;
  if (lx < 0 || ly < 0 || lx >= keys.keysX() || ly >= keys.keysY()) return -1;
  const int c = keys.first_col[static_cast<std::size_t>(lx)],
            r = keys.first_row[static_cast<std::size_t>(ly)];
  if (c > keys.last_col[static_cast<std::size_t>(lx)] ||
      r > keys.last_row[static_cast<std::size_t>(ly)])
    return -1;
  return top_key[static_cast<std::size_t>(r) * raster.cols() + c];
}

bool GlobalMap::Impl::seenThrough(const HeightGrid& heights, const Eigen::Vector3d& o,
                                  const Eigen::Vector3d& p, double res) {
  Eigen::Vector3d d = p - o;
  if (!(d.z() < 0.0)) return false;  // seen from below or level: the ray beyond rises
  d.normalize();
  const GridGeometry& g = heights.geometry();
  // Half a cell per step across the grid (a vertical ray stays in its column).
  const double horizontal = std::hypot(d.x(), d.y());
  const double step = std::min(res, 0.5 * g.resolution() / std::max(horizontal, 1e-6));
  constexpr double kSurfaceTolerance = 0.01;  // m: the ray meets a surface within noise
  constexpr int kMaxUnknown = 6;              // steps over unknown cells: a gap, not a view
  const double min_z = raster_min_z;
  int unknown = 0;
  for (double s = 0.5 * res; s < 50.0; s += step) {
    const Eigen::Vector3d q = p + s * d;
    if (q.z() < min_z) return false;
    Index cell;
    if (!g.index(Position(static_cast<float>(q.x()), static_cast<float>(q.y())), cell))
      return false;
    const float h = heights(cell);
    if (std::isnan(h)) {
      if (++unknown > kMaxUnknown) return false;
      continue;
    }
    unknown = 0;
    if (q.z() <= h + kSurfaceTolerance) return true;  // it ends on a surface behind p
  }
  return false;
}

}  // namespace predmap
