#include <predmap/common/error.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/shadow_filling.h>
#include <predmap/mapping/global_map.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/static_map.h>
#include <predmap/sim/top_view.h>

#include <octomap/OcTree.h>

#include "test_helpers.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace predmap;

namespace {

std::string tempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "predmap_test_global_map";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A robot's look around the fig5 scene from three head poses.
std::vector<Eigen::Isometry3f> lookAround() {
  const float pitch = static_cast<float>(M_PI / 4);
  return {sim::DepthCamera::headPose(0.f, 0.f, 1.65f, 0.f, pitch),
          sim::DepthCamera::headPose(0.f, -1.f, 1.65f, 0.35f, pitch),
          sim::DepthCamera::headPose(0.f, 1.f, 1.65f, -0.35f, pitch)};
}

const GlobalMap& fig5Map() {
  static const GlobalMap map = sim::buildStaticMap(sim::fig5Scenario().scene, lookAround(), 0.02);
  return map;
}

// The share of known raster cells within tol of the static scene's true heights.
double agreement(const HeightGrid& raster, const HeightGrid& truth, float tol, std::size_t* known) {
  std::size_t n = 0, ok = 0;
  for (int i = 0; i < raster.data().size(); ++i) {
    const float a = raster.data().data()[i];
    if (std::isnan(a)) continue;
    ++n;
    ok += std::abs(a - truth.data().data()[i]) <= tol;
  }
  if (known) *known = n;
  return n ? static_cast<double>(ok) / n : 0.0;
}

TEST(GlobalMap, StaticSceneFromRenderedClouds) {
  const sim::Scenario sc = sim::fig5Scenario();
  GlobalMap map = fig5Map();
  const HeightGrid& raster = map.heightRaster(sc.grid);
  const sim::TopView truth = sim::renderTopView(sim::staticPart(sc.scene), sc.grid);
  std::size_t known = 0;
  // Voxel centres are within a voxel (0.02 m) of the surface; a few cells on object edges
  // take a neighbouring column's voxel.
  EXPECT_GT(agreement(raster, truth.heights, 0.03f, &known), 0.99);
  EXPECT_GT(known, 30000u);
  Index i;
  ASSERT_TRUE(sc.grid.index(Position(1.2f, 0.2f), i));
  EXPECT_NEAR(raster(i), 0.f, 0.021f);
  ASSERT_TRUE(sc.grid.index(Position(1.6f, -0.6f), i));
  EXPECT_NEAR(raster(i), 0.1f, 0.021f);
  // The moving objects are not in it: where the ball starts, the floor.
  ASSERT_TRUE(sc.grid.index(Position(3.9f, 0.2f), i));
  EXPECT_NEAR(raster(i), 0.f, 0.021f);
  // The top of the tall box (0.6 m), seen at a grazing angle, is partly carved away by
  // rays that pass just over it (OctoMap's known grazing-angle effect): its columns show
  // the top or, where that is gone, the box's side below it; never the floor.
  std::size_t top = 0, at_top = 0;
  for (int k = 0; k < raster.data().size(); ++k)
    if (truth.labels.data().data()[k] == 2 && !std::isnan(raster.data().data()[k])) {
      ++top;
      at_top += std::abs(raster.data().data()[k] - 0.6f) <= 0.021f;
      EXPECT_GT(raster.data().data()[k], 0.4f);
      EXPECT_LT(raster.data().data()[k], 0.621f);
    }
  EXPECT_GT(top, 100u);
  EXPECT_GT(at_top, top / 2);
}

TEST(GlobalMap, RasterIsCachedUntilTheMapOrWindowChanges) {
  GlobalMap map(0.05);
  const GridGeometry g(Position(0, 0), 0.05f, 20, 20);
  const HeightGrid* first = &map.heightRaster(g);
  EXPECT_EQ(first->countKnown(), 0u);  // empty map: all unknown, no error
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(0.52f, 0.52f, 0.31f));
  const std::uint64_t before = map.revision();
  map.insertCloud(cloud, Eigen::Isometry3f(Eigen::Translation3f(0, 0, 1)));
  EXPECT_GT(map.revision(), before);
  const HeightGrid& after = map.heightRaster(g);
  EXPECT_EQ(&after, first);  // same storage, recomputed
  EXPECT_EQ(after.countKnown(), 1u);
  EXPECT_NEAR(after(10, 10), 1.325f, 0.026f);  // the voxel holding z = 1.31
  const float band_max = 1.f;
  EXPECT_EQ(map.heightRaster(g, -1.f, band_max).countKnown(), 0u);  // a band that excludes it
  EXPECT_THROW(map.heightRaster(g, 1.f, 0.f), Error);
  // A window far outside the map: unknown, no error.
  EXPECT_EQ(map.heightRaster(GridGeometry(Position(50, 50), 0.05f, 10, 10)).countKnown(), 0u);
  Eigen::Isometry3f bad = Eigen::Isometry3f::Identity();
  bad.translation().x() = NAN;
  EXPECT_THROW(map.insertCloud(cloud, bad), Error);
  EXPECT_THROW(GlobalMap(0.0), Error);
}

// The raster of the same map computed in full for window w (a fresh copy's cache).
HeightGrid fullRaster(const GlobalMap& map, const GridGeometry& w) {
  GlobalMap fresh(map);
  fresh.heightRaster(GridGeometry(w.origin(), w.resolution(), 1, 1));  // another size
  return fresh.heightRaster(w, -1.f, 2.5f);
}

bool sameHeights(const HeightGrid& a, const HeightGrid& b) {
  return a.geometry() == b.geometry() &&
         ((a.data() == b.data()) || (a.data().isNaN() && b.data().isNaN())).all();
}

// A window that follows the robot moves by whole cells: the raster shifts with it and only
// the entered strips are computed, with the same result as a full recomputation, for
// voxels of a cell (borders shared) and of 2.5 cells (cell centres on voxel borders).
TEST(GlobalMap, RasterFollowsAWindowMovedByWholeCells) {
  for (const double voxel : {0.02, 0.05}) {
    const GlobalMap map = sim::buildStaticMap(sim::fig5Scenario().scene, lookAround(), voxel);
    GlobalMap moving(map);
    GridGeometry w(Position(0.1f, -2.3f), 0.02f, 160, 180);
    moving.heightRaster(w, -1.f, 2.5f);
    for (const Index by : {Index(0, 25), Index(10, -7), Index(-3, 40), Index(0, 179),
                           Index(-159, -179), Index(80, 0), Index(0, 0)}) {
      w = w.moved(by);
      const HeightGrid& shifted = moving.heightRaster(w, -1.f, 2.5f);
      const HeightGrid full = fullRaster(map, w);
      EXPECT_TRUE(sameHeights(shifted, full)) << voxel << " by " << by.row << " " << by.col;
      EXPECT_EQ(shifted.countKnown(), full.countKnown());
    }
    EXPECT_GT(moving.heightRaster(w, -1.f, 2.5f).countKnown(), 5000u) << voxel;
    // Half a cell is not a whole-cell move: computed in full, the same as a fresh map.
    w = GridGeometry(w.origin() + Position(0.01f, 0.f), 0.02f, 160, 180);
    EXPECT_TRUE(sameHeights(moving.heightRaster(w, -1.f, 2.5f), fullRaster(map, w)));
  }
}

TEST(GlobalMap, SaveAndLoadBtAndOt) {
  const GlobalMap& map = fig5Map();
  const GridGeometry g = sim::fig5Scenario().grid;
  GlobalMap copy = map;
  const HeightGrid expect = copy.heightRaster(g);
  for (const char* name : {"fig5.bt", "fig5.ot"}) {
    map.save(tempPath(name));
    GlobalMap back = GlobalMap::load(tempPath(name));
    EXPECT_DOUBLE_EQ(back.resolution(), 0.02);
    const HeightGrid& r = back.heightRaster(g);
    EXPECT_EQ(r.countKnown(), expect.countKnown()) << name;
    EXPECT_TRUE(
        ((r.data() - expect.data()).abs() < 1e-6f || (r.data().isNaN() && expect.data().isNaN()))
            .all());
  }
}

TEST(GlobalMap, BadFilesNameThemselves) {
  const std::string corrupt = tempPath("corrupt.bt");
  std::ofstream(corrupt)
      << "# Octomap OcTree binary file\nid OcTree\nsize 9\nres 0.1\ndata\n\x01\x02";
  for (const std::string& path : {tempPath("missing.bt"), corrupt, tempPath("wrong.txt")}) {
    if (path.find("wrong") != std::string::npos) std::ofstream(path) << "x";
    try {
      GlobalMap::load(path);
      FAIL() << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(fig5Map().save("/nonexistent_dir/map.bt"), Error);
  EXPECT_THROW(fig5Map().save(tempPath("map.png")), Error);
}

TEST(ShadowFilling, FillsShadowsFromTheGlobalMapAndMarksThem) {
  const sim::Scenario sc = sim::fig5Scenario();
  std::shared_ptr<pcl::PointCloud<pcl::PointXYZ>> cloud;
  HeightGrid grid = predmap_test::projectScenario(sc, cloud);
  const std::size_t unknown_before = grid.size() - grid.countKnown();
  GlobalMap map = fig5Map();
  MaskGrid filled;
  const std::size_t n = ShadowFilling().fill(grid, map.heightRaster(sc.grid), filled);
  EXPECT_GT(n, 1000u);
  EXPECT_EQ(grid.size() - grid.countKnown(), unknown_before - n);
  EXPECT_EQ(static_cast<std::size_t>(filled.data().cast<int>().sum()), n);
  // The filled cells hold the static scene's heights (the shadows fall on the floor and
  // the static objects).
  HeightGrid only_filled = grid;
  only_filled.data() = (filled.data() == 1).select(grid.data(), HeightGrid::kUnknown);
  const sim::TopView truth = sim::renderTopView(sim::staticPart(sc.scene), sc.grid);
  EXPECT_GT(agreement(only_filled, truth.heights, 0.03f, nullptr), 0.98);
  HeightGrid other(GridGeometry(Position(0, 0), 0.02f, 10, 10));
  EXPECT_THROW(ShadowFilling().fill(other, map.heightRaster(sc.grid), filled), Error);
}

TEST(RealRecordings, HeightRasterOfGeb079) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  GlobalMap map = GlobalMap::load(dir + "/octomap/geb079.bt");
  EXPECT_NEAR(map.resolution(), 0.08, 1e-9);
  double x0, y0, z0, x1, y1, z1;
  map.tree().getMetricMin(x0, y0, z0);
  map.tree().getMetricMax(x1, y1, z1);
  // A 9.6 m x 9.6 m window in the middle of the building floor, with cells on the voxel
  // lattice (multiples of 0.08 m), so each cell is exactly one voxel column.
  const float res = 0.08f;
  const Position centre(std::round(static_cast<float>(0.5 * (x0 + x1)) / res) * res,
                        std::round(static_cast<float>(0.5 * (y0 + y1)) / res) * res);
  const GridGeometry g(centre - Position(60 * res, 60 * res), res, 120, 120);
  const HeightGrid& r = map.heightRaster(g);
  ASSERT_GT(r.countKnown(), 1000u);
  EXPECT_TRUE((r.data().isNaN() || (r.data() >= z0 && r.data() <= z1)).all());
  // Every 7th column against a direct search down the column, voxel by voxel.
  int checked = 0;
  for (int row = 0; row < g.rows(); row += 7)
    for (int col = 0; col < g.cols(); col += 7) {
      const Position p = g.cellCentre(Index(row, col));
      float best = NAN;
      for (double z = z1 - 0.5 * res; z >= z0; z -= res) {
        const octomap::OcTreeNode* node = map.tree().search(p.x(), p.y(), z);
        if (node && map.tree().isNodeOccupied(node)) {
          best = static_cast<float>(z);
          break;
        }
      }
      if (std::isnan(best)) {
        EXPECT_TRUE(std::isnan(r(row, col))) << row << "," << col;
      } else {
        EXPECT_NEAR(r(row, col), best, 0.041f) << row << "," << col;
        ++checked;
      }
    }
  EXPECT_GT(checked, 10);
}

}  // namespace
