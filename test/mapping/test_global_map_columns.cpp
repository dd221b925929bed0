// GlobalMap::integrateHeights' hits (step 1, global_map_columns.cpp) against a plain
// cell-by-cell reference: per voxel column, the mean of the used cells within 2 clear_margin
// of its highest used cell within range, for voxels finer than, as fine as and coarser than
// the cells (runs of 1 to 13 cells per voxel column), with unknown, excluded, lone, out of
// band and out of range cells; and the raster's cells, which show a hit, the mean of the
// cells below it where a cell was measured there, or nothing where no cell reached.
#include <predmap/mapping/global_map.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace predmap;

namespace {

constexpr float kMinZ = -1.f, kMaxZ = 2.5f;

// Random heights around a slope, a quarter unknown, a few out of the band.
HeightGrid randomHeights(const GridGeometry& g, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f), noise(-0.05f, 0.05f);
  HeightGrid h(g);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const float p = u(rng);
      if (p < 0.25f) continue;  // unknown
      h(r, c) = p > 0.99f ? 3.f : 0.2f + 0.01f * static_cast<float>(r % 17) + noise(rng);
    }
  return h;
}

// A voxel column's hit: the mean height and, of its 8 x 8 sub-cells, those that the
// cells in the mean overlap (near) and those that the used cells in range below them
// overlap; and the mean of those below that lie near the column's lowest used cell in range.
struct Hit {
  float z = 0.f, below_z = NAN;  // the mean of the cells near the top, and below them
  std::set<std::pair<int, int>> near, below, shadow;  // shadow: unknown cells hidden by the top
  bool beside(const std::pair<int, int>& sub_cell) const {  // GlobalMap's Surface::beside
    return below.count(sub_cell) && !near.count(sub_cell);
  }
  // GlobalMap's Surface::unseen in a map that held nothing: the shadow's, where no used cell
  // reached.
  bool unseen(const std::pair<int, int>& sub_cell) const {
    return shadow.count(sub_cell) && !near.count(sub_cell) && !below.count(sub_cell);
  }
};

// The sub-cell (along one axis) of a coordinate in its voxel.
int subCell(double x, const octomap::OcTree& keys) {
  const double res = keys.getResolution(), low = keys.keyToCoord(keys.coordToKey(x)) - 0.5 * res;
  return std::clamp(static_cast<int>(std::floor((x - low) / (res / 8))), 0, 7);
}

// The sub-cells of x's voxel (along one axis) that [x - half, x + half) overlaps.
std::vector<int> subCellsOverlapped(double x, double half, const octomap::OcTree& keys) {
  const double res = keys.getResolution(), low = keys.keyToCoord(keys.coordToKey(x)) - 0.5 * res;
  std::vector<int> out;
  for (int i = 0; i < 8; ++i)
    if (low + i * res / 8 < x + half && low + (i + 1) * res / 8 > x - half) out.push_back(i);
  return out;
}

// Whether unknown cell (r, c) is hidden by a surface at least at height level: the first
// known cell toward the sensor, up to 8 cells away, is that high, and the first known cell
// beyond it, up to 150 cells away, is lower.
bool shadowed(const HeightGrid& h, int r, int c, const Eigen::Vector3f& origin, float level) {
  const GridGeometry& g = h.geometry();
  const Position p = g.cellCentre(Index(r, c));
  const Eigen::Vector2f to(origin.x() - p.x(), origin.y() - p.y());
  const float d = to.norm();
  if (!(d > g.resolution())) return false;
  const Eigen::Vector2f step = to * (g.resolution() / d);
  int first_known = 0;
  Index i;
  for (int s = 1; s <= 8 && !first_known; ++s) {
    if (!g.index(p + static_cast<float>(s) * step, i)) return false;
    if (!std::isnan(h(i))) first_known = s;
  }
  if (!first_known || !(h(i) >= level)) return false;
  for (int s = 1; s <= 150; ++s) {
    if (!g.index(p - static_cast<float>(s) * step, i)) return false;
    if (!std::isnan(h(i))) return h(i) < level;
  }
  return false;
}

// The hit of every voxel column (x, y key), computed cell by cell in row-major order.
std::map<std::pair<int, int>, Hit> referenceHits(const HeightGrid& h, const MaskGrid& exclude,
                                                 const Eigen::Vector3f& origin,
                                                 const GlobalMap::Integration& p,
                                                 const octomap::OcTree& keys) {
  const GridGeometry& g = h.geometry();
  const auto known = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < g.rows() && c < g.cols() && !std::isnan(h(r, c));
  };
  const auto used = [&](int r, int c) {
    if (!(h(r, c) >= kMinZ && h(r, c) <= kMaxZ) || exclude(r, c)) return false;
    int support = 0;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) support += known(r + dr, c + dc);
    return support >= p.min_support;
  };
  const auto column = [&](int r, int c) {
    const Position q = g.cellCentre(Index(r, c));
    return std::make_pair(static_cast<int>(keys.coordToKey(q.x())),
                          static_cast<int>(keys.coordToKey(q.y())));
  };
  std::map<std::pair<int, int>, float> top, bottom;  // the highest and lowest used in range
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const Position q = g.cellCentre(Index(r, c));
      if (!used(r, c) || (Eigen::Vector3f(q.x(), q.y(), h(r, c)) - origin).norm() > p.max_range)
        continue;
      const auto it = top.emplace(column(r, c), h(r, c)).first;
      it->second = std::max(it->second, h(r, c));
      const auto low = bottom.emplace(column(r, c), h(r, c)).first;
      low->second = std::min(low->second, h(r, c));
    }
  std::map<std::pair<int, int>, std::pair<float, int>> sum, below_sum;
  std::map<std::pair<int, int>, Hit> hits;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const auto t = top.find(column(r, c));
      const Position q = g.cellCentre(Index(r, c));
      const double half = 0.5 * g.resolution();
      if (std::isnan(h(r, c)) && !exclude(r, c) && t != top.end() &&
          shadowed(h, r, c, origin, t->second - 2.f * p.clear_margin)) {
        Hit& hit = hits[column(r, c)];
        for (const int j : subCellsOverlapped(q.y(), half, keys))
          for (const int i : subCellsOverlapped(q.x(), half, keys)) hit.shadow.emplace(i, j);
      }
      if (!used(r, c) || t == top.end() || h(r, c) > t->second) continue;
      const bool below = h(r, c) < t->second - 2.f * p.clear_margin;
      if (below && (Eigen::Vector3f(q.x(), q.y(), h(r, c)) - origin).norm() > p.max_range)
        continue;  // below: within range only
      Hit& hit = hits[column(r, c)];
      for (const int j : subCellsOverlapped(q.y(), half, keys))
        for (const int i : subCellsOverlapped(q.x(), half, keys))
          (below ? hit.below : hit.near).emplace(i, j);
      // Below: into the mean of the cells near the lowest only (not a face between the two).
      if (below && h(r, c) > bottom[column(r, c)] + 2.f * p.clear_margin) continue;
      auto& s = (below ? below_sum : sum)[column(r, c)];
      s.first += h(r, c);
      ++s.second;
    }
  for (const auto& [key, s] : sum) hits[key].z = s.first / static_cast<float>(s.second);
  for (const auto& [key, s] : below_sum) hits[key].below_z = s.first / static_cast<float>(s.second);
  return hits;
}

}  // namespace

TEST(GlobalMapColumns, EachColumnsHitIsTheMeanOfItsCellsNearItsHighest) {
  // 2 cm cells whose centres lie nowhere near a voxel border (an offset of 3.1 mm and 8.7 mm),
  // so that the column of a cell is plain floor(coordinate / voxel) in the reference too.
  const GridGeometry g(Position(0.5031f, -0.7013f), 0.02f, 60, 70);
  const Eigen::Vector3f origin(0.9f, 0.f, 1.f);
  for (const double voxel : {0.01, 0.03, 0.05, 0.07, 0.1, 0.25}) {
    SCOPED_TRACE("voxel " + std::to_string(voxel));
    const HeightGrid h = randomHeights(g, 7);
    MaskGrid exclude(g, 0);
    std::mt19937 rng(3);
    for (std::size_t i = 0; i < exclude.size(); ++i) exclude.data().data()[i] = rng() % 10 == 0;
    GlobalMap::Integration p;
    p.max_range = 1.0;  // about half of the grid
    GlobalMap map(voxel);
    map.integrateHeights(h, &exclude, origin, kMinZ, kMaxZ, p);
    const auto hits = referenceHits(h, exclude, origin, p, map.tree());
    ASSERT_GT(hits.size(), 10u);
    // In a map that held nothing, each hit is its column's only voxel, at its measured height:
    // the raster shows it on the cells of the column but those whose centres were measured
    // below it, which show that surface's mean height, and those whose centres no cell
    // reached, which stay unknown; nothing where no hit was.
    const HeightGrid& raster = map.heightRaster(g, kMinZ, kMaxZ);
    std::size_t shown = 0, beside = 0, unseen = 0;
    for (int r = 0; r < g.rows(); ++r)
      for (int c = 0; c < g.cols(); ++c) {
        const Position q = g.cellCentre(Index(r, c));
        const auto it = hits.find({static_cast<int>(map.tree().coordToKey(q.x())),
                                   static_cast<int>(map.tree().coordToKey(q.y()))});
        if (it == hits.end()) {
          EXPECT_TRUE(std::isnan(raster(r, c))) << "cell " << r << ", " << c;
          continue;
        }
        const std::pair<int, int> sub{subCell(q.x(), map.tree()), subCell(q.y(), map.tree())};
        if (it->second.unseen(sub)) {
          EXPECT_TRUE(std::isnan(raster(r, c))) << "cell " << r << ", " << c;
          ++unseen;
          continue;
        }
        const bool below = it->second.beside(sub);
        EXPECT_NEAR(raster(r, c), below ? it->second.below_z : it->second.z, 1e-6f)
            << "cell " << r << ", " << c;
        shown += !below;
        beside += below;
      }
    EXPECT_GE(shown, hits.size());
    // The slope's steps of 0.16 m every 17 rows and the noise's 0.1 m put cells below a
    // column's top (more than 2 clear_margin) wherever a column holds a step.
    if (voxel > 0.03) {
      EXPECT_GT(beside, 0u);
    }
    // A quarter of the cells are unknown: coarser voxels than cells hold some in the shadow
    // of their column's top.
    if (voxel > 0.03) {
      EXPECT_GT(unseen, 0u);
    }
  }
}
