// ObjectDetection's shortcut for groups that stand apart (Parameters::isolated_shortcut)
// against its cell-level passes: the same objects, on the simulator's scenes through both
// paths and on hand-made scenes where the shortcut must step aside; and its helpers.
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>
#include <predmap/tracking/object_detection.h>

#include <gtest/gtest.h>

#include "tracking/object_detection_detail.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <tuple>

using namespace predmap;

namespace {

std::vector<std::tuple<int, int, float>> sortedCells(const Object& o) {
  std::vector<std::tuple<int, int, float>> cells;
  for (const Object::Cell& c : o.cells)
    cells.emplace_back(o.cell.row + c.dr, o.cell.col + c.dc, c.h);
  std::sort(cells.begin(), cells.end());
  return cells;
}

// Whether o's cells come in row order (the shortcut's; the cell-level passes list a
// segment's cells in the order its region grew, then the support's beside them).
bool inRowOrder(const Object& o) {
  return std::is_sorted(o.cells.begin(), o.cells.end(),
                        [](const Object::Cell& a, const Object::Cell& b) {
                          return std::tie(a.dr, a.dc) < std::tie(b.dr, b.dc);
                        });
}

// The same objects in the same order, each with the same cells (in any order) and the same
// description; the centroid's height may differ in its last bits (its sum runs in another
// order).
void expectSameObjects(const std::vector<Object>& shortcut, const std::vector<Object>& cells,
                       const std::string& what) {
  ASSERT_EQ(shortcut.size(), cells.size()) << what;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Object &a = shortcut[i], &b = cells[i];
    EXPECT_EQ(sortedCells(a), sortedCells(b)) << what << " object " << i;
    EXPECT_EQ(a.cell, b.cell) << what << " object " << i;
    EXPECT_EQ(a.segments, b.segments) << what << " object " << i;
    EXPECT_EQ(a.area, b.area) << what << " object " << i;
    EXPECT_EQ(a.height, b.height) << what << " object " << i;
    EXPECT_EQ(a.centroid.head<2>(), b.centroid.head<2>()) << what << " object " << i;
    EXPECT_NEAR(a.centroid.z(), b.centroid.z(), 1e-6f) << what << " object " << i;
    EXPECT_EQ(a.top_share, b.top_share) << what << " object " << i;
    EXPECT_EQ(a.top_centre, b.top_centre) << what << " object " << i;
    EXPECT_EQ(a.min, b.min) << what << " object " << i;
    EXPECT_EQ(a.max, b.max) << what << " object " << i;
  }
}

// Median, normals and segmentation of one height grid; detection with and without the
// shortcut.
struct Both {
  MedianFilter3x3 median;
  GridNormals normals;
  PlanarSegmentation segmentation;
  ObjectDetection with, without;
  HeightGrid filtered;
  NormalGrid n;
  SegmentationResult seg;
  std::vector<Object> a, b;
  Both() {
    ObjectDetection::Parameters p;
    p.isolated_shortcut = false;
    without.setParameters(p);
  }
  // The number of objects whose cells came in row order from the shortcut only.
  int run(const HeightGrid& g, const std::string& what) {
    median.filter(g, filtered);
    normals.compute(filtered, n);
    segmentation.segment(filtered, n, seg);
    with.detect(filtered, seg, 0.0, a);
    without.detect(filtered, seg, 0.0, b);
    expectSameObjects(a, b, what);
    int taken = 0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
      taken += inRowOrder(a[i]) && !inRowOrder(b[i]);
    return taken;
  }
};

}  // namespace

TEST(ObjectDetectionShortcut, TheSameObjectsAsTheCellLevelPassesOnTopViews) {
  int objects = 0, taken = 0, objects_exact = 0, taken_exact = 0;
  for (std::uint32_t s = 0; s <= 8; ++s) {
    const sim::Scenario sc = s == 0 ? sim::fig5Scenario() : sim::randomScenario(s);
    const sim::Simulation sim(sc.scene);
    for (const float noise : {0.f, 0.01f, 0.02f}) {
      Both both;
      for (int f = 0; f < 4; ++f) {
        const std::string what = "scene " + std::to_string(s) + " noise " + std::to_string(noise) +
                                 " frame " + std::to_string(f);
        const int t = both.run(
            sim::renderTopView(sim.sceneAt(f * 0.5), sc.grid, noise, 100 * s + f).heights, what);
        (noise == 0.f ? taken_exact : taken) += t;
        (noise == 0.f ? objects_exact : objects) += static_cast<int>(both.a.size());
      }
    }
  }
  // The shortcut is taken for nearly every object of a true top view, and for some 1 in 2
  // under noise (which breaks some objects' segments into more pieces, low cells that touch
  // no raised one, or objects that come within 3 cells of a patch of noise).
  EXPECT_GE(taken_exact, objects_exact * 9 / 10) << taken_exact << " of " << objects_exact;
  EXPECT_GT(taken, objects / 3) << taken << " of " << objects;
}

TEST(ObjectDetectionShortcut, TheSameObjectsAsTheCellLevelPassesThroughTheCamera) {
  // The camera path: shadows, a far floor in strips, objects cut by the image's border, the
  // raw heights' unseen cells (corner joins) and the range rise.
  int objects = 0;
  for (std::uint32_t s = 0; s <= 4; ++s) {
    const sim::Scenario sc = s == 0 ? sim::fig5Scenario() : sim::randomScenario(s);
    const sim::Simulation sim(sc.scene);
    PipelineConfig with;
    with.grid = sc.grid;
    PipelineConfig without = with;
    without.detection.isolated_shortcut = false;
    Pipeline a(with), b(without);
    for (int f = 0; f < 6; ++f) {
      const double t = f / 15.0;
      auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      const Eigen::Isometry3f pose = sc.cameraPoseAt(t);
      sim::DepthCamera().render(sim.sceneAt(t), pose, *cloud);
      a.update<pcl::PointXYZ>(cloud, pose, t);
      b.update<pcl::PointXYZ>(cloud, pose, t);
      expectSameObjects(a.objects(), b.objects(),
                        "scene " + std::to_string(s) + " frame " + std::to_string(f));
      objects += static_cast<int>(a.objects().size());
    }
  }
  EXPECT_GT(objects, 20);
}

TEST(ObjectDetectionShortcut, StepsAsideForNearObjectsStepsSaddlesAndTheGridsBorder) {
  const GridGeometry grid(Position(0.5f, -2.f), 0.02f, 200, 200);
  // Two boxes 1 to 7 cells apart. Within 3 cells (rows plus columns) of each other, the
  // support's cells between them may go to either, so neither takes the shortcut; 1 or 2
  // cells apart their rims touch (one group: one object, which may take it).
  for (const float gap : {0.02f, 0.04f, 0.06f, 0.08f, 0.1f, 0.14f}) {
    sim::Scene scene;
    scene.objects.push_back(sim::Primitive::box({2.f, 0.f, 0.1f}, {0.3f, 0.3f, 0.2f}));
    scene.objects.push_back(sim::Primitive::box({2.f, 0.3f + gap, 0.15f}, {0.3f, 0.3f, 0.3f}));
    Both both;
    const int taken =
        both.run(sim::renderTopView(scene, grid).heights, "gap " + std::to_string(gap));
    EXPECT_EQ(both.a.size(), gap < 0.05f ? 1u : 2u) << "gap " << gap;
    if (gap > 0.05f) {
      EXPECT_EQ(taken, gap < 0.07f ? 0 : 2) << "gap " << gap;
    }
  }
  // A box cut by the grid's border, a low bar against a tall block (a step), two columns
  // joined by a bridge (a saddle), a U of three boxes (rows of two runs, one piece), a ball.
  std::vector<std::pair<std::string, sim::Scene>> scenes(5);
  scenes[0].first = "border";
  scenes[0].second.objects.push_back(sim::Primitive::box({0.55f, 0.f, 0.1f}, {0.3f, 0.3f, 0.2f}));
  scenes[1].first = "step";
  scenes[1].second.objects.push_back(sim::Primitive::box({2.f, 0.f, 0.3f}, {0.4f, 0.4f, 0.6f}));
  scenes[1].second.objects.push_back(
      sim::Primitive::box({2.f, 0.22f, 0.025f}, {0.4f, 0.04f, 0.05f}));
  scenes[2].first = "saddle";
  scenes[2].second.objects.push_back(sim::Primitive::cylinder({2.f, -0.25f, 0.875f}, 0.15f, 1.75f));
  scenes[2].second.objects.push_back(sim::Primitive::cylinder({2.f, 0.25f, 0.875f}, 0.15f, 1.75f));
  scenes[2].second.objects.push_back(sim::Primitive::box({2.f, 0.f, 0.6f}, {0.2f, 0.3f, 1.2f}));
  scenes[3].first = "U";
  scenes[3].second.objects.push_back(sim::Primitive::box({2.f, -0.2f, 0.1f}, {0.4f, 0.1f, 0.2f}));
  scenes[3].second.objects.push_back(sim::Primitive::box({2.f, 0.2f, 0.1f}, {0.4f, 0.1f, 0.2f}));
  scenes[3].second.objects.push_back(sim::Primitive::box({2.15f, 0.f, 0.1f}, {0.1f, 0.3f, 0.2f}));
  scenes[4].first = "ball";
  scenes[4].second.objects.push_back(sim::Primitive::sphere({2.f, 0.f, 0.15f}, 0.15f));
  for (const auto& [name, scene] : scenes)
    for (std::uint32_t seed : {0u, 1u, 2u}) {
      Both both;
      both.run(sim::renderTopView(scene, grid, seed ? 0.005f : 0.f, seed).heights,
               name + " seed " + std::to_string(seed));
      EXPECT_FALSE(both.a.empty()) << name;
    }
  // A grid that is one plane is its own support: nothing to take.
  Both both;
  both.run(HeightGrid(grid, 0.3f), "one plane");
  EXPECT_TRUE(both.a.empty());
}

TEST(ObjectDetectionShortcut, RowOfOffsetIsTheDivision) {
  std::mt19937 rng(3);
  for (const std::uint32_t cols : {1u, 2u, 3u, 7u, 200u, 201u, 640u, 1023u, 1024u, 4097u, 65535u}) {
    const detail::RowOfOffset rowOf(cols, std::uint64_t{1} << detail::RowOfOffset::kOffsetBits);
    for (std::uint32_t i = 0; i < 300000; ++i) ASSERT_EQ(rowOf(i), i / cols) << cols << " " << i;
    std::uniform_int_distribution<std::uint32_t> any(0,
                                                     (1u << detail::RowOfOffset::kOffsetBits) - 1);
    for (int k = 0; k < 100000; ++k) {
      const std::uint32_t i = any(rng);
      ASSERT_EQ(rowOf(i), i / cols) << cols << " " << i;
    }
    for (std::uint32_t i = (1u << detail::RowOfOffset::kOffsetBits) - 1000;
         i < (1u << detail::RowOfOffset::kOffsetBits); ++i)
      ASSERT_EQ(rowOf(i), i / cols) << cols << " " << i;
  }
  // A grid of more cells divides.
  const detail::RowOfOffset big(70000u, std::uint64_t{70000} * 70000);
  EXPECT_EQ(big(4000000000u), 4000000000u / 70000u);
}

TEST(ObjectDetectionShortcut, OrderKeysOrderAsTheFloatsDo) {
  std::vector<float> v = {-std::numeric_limits<float>::infinity(),
                          -1e30f,
                          -2.f,
                          -1e-40f,
                          0.f,
                          1e-40f,
                          1e-30f,
                          0.5f,
                          3.f,
                          std::numeric_limits<float>::infinity()};
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-10.f, 10.f);
  for (int k = 0; k < 1000; ++k) v.push_back(u(rng));
  for (const float a : v) {
    EXPECT_EQ(detail::fromOrderKey(detail::orderKey(a)), a);
    for (const float b : {-3.f, -0.25f, 0.f, 0.25f, 2.f})
      EXPECT_EQ(detail::orderKey(a) < detail::orderKey(b), a < b) << a << " " << b;
  }
  // A NaN's key lies beyond every number's, so a NaN fails the shortcut's range test.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_GT(detail::orderKey(nan), detail::orderKey(std::numeric_limits<float>::infinity()));
  EXPECT_LT(detail::orderKey(-nan), detail::orderKey(-std::numeric_limits<float>::infinity()));
}
