// GlobalMap::integrateHeights' hits (step 1, global_map_columns.cpp) against a plain
// cell-by-cell reference: per voxel column, the mean of the used cells within 2 clear_margin
// of its highest used cell within range, for voxels finer than, as fine as and coarser than
// the cells (runs of 1 to 13 cells per voxel column), with unknown, excluded, lone, out of
// band and out of range cells.
#include <predmap/mapping/global_map.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <utility>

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

// The hit of every voxel column (x, y key), computed cell by cell in row-major order.
std::map<std::pair<int, int>, float> referenceHits(const HeightGrid& h, const MaskGrid& exclude,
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
  std::map<std::pair<int, int>, float> top;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const Position q = g.cellCentre(Index(r, c));
      if (!used(r, c) || (Eigen::Vector3f(q.x(), q.y(), h(r, c)) - origin).norm() > p.max_range)
        continue;
      const auto it = top.emplace(column(r, c), h(r, c)).first;
      it->second = std::max(it->second, h(r, c));
    }
  std::map<std::pair<int, int>, std::pair<float, int>> sum;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const auto t = top.find(column(r, c));
      if (!used(r, c) || t == top.end()) continue;
      if (h(r, c) < t->second - 2.f * p.clear_margin || h(r, c) > t->second) continue;
      auto& s = sum[column(r, c)];
      s.first += h(r, c);
      ++s.second;
    }
  std::map<std::pair<int, int>, float> mean;
  for (const auto& [key, s] : sum) mean[key] = s.first / static_cast<float>(s.second);
  return mean;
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
    // the raster shows it on every cell of the column, and nothing where no hit was.
    const HeightGrid& raster = map.heightRaster(g, kMinZ, kMaxZ);
    std::size_t shown = 0;
    for (int r = 0; r < g.rows(); ++r)
      for (int c = 0; c < g.cols(); ++c) {
        const Position q = g.cellCentre(Index(r, c));
        const auto it = hits.find({static_cast<int>(map.tree().coordToKey(q.x())),
                                   static_cast<int>(map.tree().coordToKey(q.y()))});
        if (it == hits.end()) {
          EXPECT_TRUE(std::isnan(raster(r, c))) << "cell " << r << ", " << c;
          continue;
        }
        EXPECT_NEAR(raster(r, c), it->second, 1e-6f) << "cell " << r << ", " << c;
        ++shown;
      }
    EXPECT_GE(shown, hits.size());
  }
}
