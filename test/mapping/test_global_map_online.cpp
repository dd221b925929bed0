// GlobalMap::integrateHeights (the online map) on rendered camera frames: heights against
// the truth, boxes that vanish and appear, excluded cells, the incremental raster against a
// full recomputation, measured heights through .bt files, bad input; and the Pipeline's use
// of it (moving objects kept out, pose jumps, voxel sizes that do not fit the grid).
#include <predmap/common/error.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/mapping/global_map.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/static_map.h>
#include <predmap/sim/top_view.h>

#include <octomap/OcTree.h>

#include "test_helpers.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

using namespace predmap;

namespace {

const GridGeometry kGrid(Position(0.5f, -2.f), 0.02f, 200, 200);
const Eigen::Isometry3f kCamera =
    sim::DepthCamera::headPose(0.f, 0.f, 1.65f, 0.f, static_cast<float>(M_PI / 4));
constexpr float kMinZ = -1.f, kMaxZ = 2.5f;

// The camera's median-filtered height grid of a scene, as the pipeline integrates it.
HeightGrid measure(const sim::Scene& scene, float noise = 0.002f, std::uint32_t seed = 1) {
  sim::DepthCamera camera;
  sim::DepthNoise n;
  n.sigma_quadratic = noise;
  n.seed = seed;
  camera.setNoise(n);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  camera.render(scene, kCamera, *cloud);
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setGridGeometry(kGrid);
  proj.setHeightBand(kMinZ, kMaxZ);
  proj.setSensorPose(kCamera);
  proj.setInputCloud(cloud);
  HeightGrid raw, filtered;
  proj.filter(raw);
  MedianFilter3x3().filter(raw, filtered);
  return filtered;
}

GlobalMap::IntegrationStats integrate(GlobalMap& map, const HeightGrid& h,
                                      const MaskGrid* exclude = nullptr) {
  return map.integrateHeights(h, exclude, kCamera.translation(), kMinZ, kMaxZ,
                              GlobalMap::Integration());
}

sim::Scene floorWith(const std::vector<sim::Primitive>& objects) {
  sim::Scene s;
  s.objects = objects;
  return s;
}

const sim::Primitive kBox = sim::Primitive::box({2.2f, 0.3f, 0.15f}, {0.4f, 0.4f, 0.3f});

// The mean raster height over the box's footprint (shrunk by a cell), NaN if none known.
float heightOverBox(const HeightGrid& raster) {
  double sum = 0;
  int n = 0;
  for (float y = 0.12f; y <= 0.48f; y += 0.02f)
    for (float x = 2.02f; x <= 2.38f; x += 0.02f) {
      Index i = Index::Zero();
      if (!raster.geometry().index(Position(x, y), i) || std::isnan(raster(i))) continue;
      sum += raster(i);
      ++n;
    }
  return n ? static_cast<float>(sum / n) : NAN;
}

}  // namespace

TEST(GlobalMapOnline, HeightsAreMeasuredNotVoxelCentres) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Scene still = sim::staticPart(sc.scene);
  GlobalMap map(0.05);
  for (std::uint32_t f = 0; f < 6; ++f) integrate(map, measure(still, 0.002f, f + 1));
  const HeightGrid& raster = map.heightRaster(kGrid, kMinZ, kMaxZ);
  const HeightGrid truth = sim::renderTopView(still, kGrid).heights;
  const HeightGrid seen = measure(still);
  // Where the camera sees a cell within the integration's range (4.5 m), the map knows it,
  // at the measured surface: 5 cm voxels whose centres would be 2.5 cm off.
  long both = 0, close = 0, known = 0;
  for (int r = 0; r < kGrid.rows(); ++r)
    for (int c = 0; c < kGrid.cols(); ++c) {
      const Position p = kGrid.cellCentre(Index(r, c));
      if (std::isnan(seen(r, c)) ||
          (Eigen::Vector3f(p.x(), p.y(), seen(r, c)) - kCamera.translation()).norm() > 4.45f)
        continue;
      ++known;
      if (std::isnan(raster(r, c))) continue;
      ++both;
      close += std::abs(raster(r, c) - truth(r, c)) <= 0.015f;
    }
  EXPECT_GT(static_cast<double>(both) / known, 0.98);
  EXPECT_GT(static_cast<double>(close) / both, 0.97);
}

// A box whose far edges lie a little past a voxel border, 1.5 and 3.5 cm short of the
// voxel's far side: the voxel columns over those edges hold the box on part of their cells
// only, and the camera sees the floor beside its +y side. The raster shows the box's height
// where a measurement did, and the floor's on the floor seen beside it (those columns' cells
// took the box's height whole: the box grew 3.5 cm over that floor). Cells never measured
// (its shadow behind the +x side) stay unknown: they took the box's height too, and a head
// camera that no longer saw the box then met a 3.5 cm strip of it behind the box.
TEST(GlobalMapOnline, ARememberedBoxKeepsItsOutlineNotItsVoxelColumns) {
  const sim::Primitive box = sim::Primitive::box({2.185f, 0.285f, 0.15f}, {0.34f, 0.34f, 0.3f});
  GlobalMap map(0.05);
  MaskGrid raised_seen(kGrid, 0), floor_seen(kGrid, 0);  // some frame measured the cell so
  for (std::uint32_t f = 0; f < 4; ++f) {
    const HeightGrid h = measure(floorWith({box}), 0.002f, f + 1);
    for (std::size_t i = 0; i < h.size(); ++i) {
      raised_seen.data().data()[i] |= h.data().data()[i] > 0.1f;
      floor_seen.data().data()[i] |= h.data().data()[i] < 0.05f;
    }
    integrate(map, h);
  }
  const HeightGrid& raster = map.heightRaster(kGrid, kMinZ, kMaxZ);
  int floor_beside = 0, raised_on_floor = 0, raised_unseen = 0, unknown_unseen = 0, inside = 0,
      top_inside = 0, unseen_all = 0;
  for (int r = 0; r < kGrid.rows(); ++r)
    for (int c = 0; c < kGrid.cols(); ++c) {
      const Position p = kGrid.cellCentre(Index(r, c));
      // Distance outside the box's outline (negative inside), by the larger axis.
      const float out = std::max(std::abs(p.x() - 2.185f), std::abs(p.y() - 0.285f)) - 0.17f;
      const bool raised = raster(r, c) > 0.1f;
      if (out > 0.011f && out < 0.06f) {
        const bool floor_only = floor_seen(r, c) && !raised_seen(r, c);
        floor_beside += floor_only;
        raised_on_floor += floor_only && !(raster(r, c) < 0.05f);
        const bool unseen = !floor_seen(r, c) && !raised_seen(r, c);
        raised_unseen += unseen && raised;
        unseen_all += unseen;
        // In the box's edge voxels (its far sides lie 1.5 and 3.5 cm short of theirs).
        unknown_unseen += unseen && out < 0.035f && std::isnan(raster(r, c));
      } else if (out < -0.021f) {
        ++inside;
        top_inside += std::abs(raster(r, c) - 0.3f) < 0.02f;
      }
    }
  EXPECT_GT(floor_beside, 20);
  EXPECT_EQ(raised_on_floor, 0) << "of " << floor_beside << " floor cells 1-6 cm beside the box";
  // (A few at the +y side's far end, whose ray toward the camera runs along the side's
  // shadow for more than 16 cm, keep it.)
  EXPECT_LE(raised_unseen, unseen_all / 10)
      << "of " << unseen_all << " cells never measured 1-6 cm beside the box";
  EXPECT_GT(unknown_unseen, 10) << "the shadow's cells in the edge voxels";
  EXPECT_GT(top_inside, 0.97 * inside) << "of " << inside << " cells inside the box";
}

TEST(GlobalMapOnline, AVanishedBoxLeavesWithinFourIntegrationsAndANewOneJoinsAtOnce) {
  GlobalMap map(0.05);
  const HeightGrid with_box = measure(floorWith({kBox}));
  const HeightGrid without = measure(floorWith({}));
  for (int i = 0; i < 10; ++i) integrate(map, with_box);  // saturated
  EXPECT_NEAR(heightOverBox(map.heightRaster(kGrid, kMinZ, kMaxZ)), 0.3f, 0.01f);
  int frames = 0;
  while (frames < 20 && heightOverBox(map.heightRaster(kGrid, kMinZ, kMaxZ)) > 0.02f) {
    integrate(map, without);
    ++frames;
  }
  // Clamped at 0.8 (1.39 log-odds), a miss -0.41: free after the 4th miss.
  EXPECT_EQ(frames, 4);
  // The floor as measured: the projection keeps each cell's highest point, ~1.3 cm up here.
  EXPECT_NEAR(heightOverBox(map.heightRaster(kGrid, kMinZ, kMaxZ)), heightOverBox(without), 0.003f);
  EXPECT_EQ(map.occupancyAt(Eigen::Vector3f(2.2f, 0.3f, 0.32f)), 0)
      << "the box's top voxel is free now";
  // Back again: a box that comes to rest is in the map at its first integration.
  integrate(map, with_box);
  EXPECT_NEAR(heightOverBox(map.heightRaster(kGrid, kMinZ, kMaxZ)), 0.3f, 0.02f);
}

TEST(GlobalMapOnline, ExcludedCellsNeverEnterTheMap) {
  GlobalMap map(0.05);
  const HeightGrid h = measure(floorWith({kBox}));
  // The box (x 2.0..2.4, y 0.1..0.5) and 6 cm around it.
  MaskGrid exclude(kGrid, 0);
  for (int r = 102; r < 128; ++r)
    for (int c = 72; c < 98; ++c) exclude(r, c) = 1;
  for (int i = 0; i < 3; ++i) integrate(map, h, &exclude);
  EXPECT_TRUE(std::isnan(heightOverBox(map.heightRaster(kGrid, kMinZ, kMaxZ))));
  EXPECT_EQ(map.occupancyAt(Eigen::Vector3f(2.2f, 0.3f, 0.32f)), -1);
  EXPECT_GT(map.heightRaster(kGrid, kMinZ, kMaxZ).countKnown(), 20000u) << "the rest is mapped";
}

// A lone measured cell (the noise's tail thrown into a shadow) stays out of the map; the
// same cells in a row of three (a sparse far floor's stripe) go in.
TEST(GlobalMapOnline, LoneCellsStayOutAndStripesGoIn) {
  HeightGrid h(kGrid);
  h(60, 100) = 0.04f;                               // lone
  h(80, 100) = h(80, 101) = h(80, 102) = 0.01f;     // a stripe
  h(100, 100) = h(101, 101) = h(102, 102) = 0.02f;  // a diagonal: 2 or 3 of 9 each
  GlobalMap map(0.05);
  integrate(map, h);
  const HeightGrid& raster = map.heightRaster(kGrid, kMinZ, kMaxZ);
  EXPECT_TRUE(std::isnan(raster(60, 100)));
  EXPECT_NEAR(raster(80, 101), 0.01f, 1e-4f);
  EXPECT_NEAR(raster(101, 101), 0.02f, 1e-4f) << "its centre cell has three of nine";
  GlobalMap::Integration every;
  every.min_support = 1;
  GlobalMap all(0.05);
  all.integrateHeights(h, nullptr, kCamera.translation(), kMinZ, kMaxZ, every);
  EXPECT_NEAR(all.heightRaster(kGrid, kMinZ, kMaxZ)(60, 100), 0.04f, 1e-4f);
}

TEST(GlobalMapOnline, IncrementalRasterEqualsAFullRecomputation) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  GlobalMap map(0.05);
  for (int f = 0; f < 40; f += 2) integrate(map, measure(sim.sceneAt(f / 15.0), 0.002f, f + 1));
  const HeightGrid incremental = map.heightRaster(kGrid, kMinZ, kMaxZ);
  map.heightRaster(kGrid, kMinZ, kMaxZ + 1.f);  // another band: a full recomputation ...
  const HeightGrid& full = map.heightRaster(kGrid, kMinZ, kMaxZ);  // ... and back
  ASSERT_GT(full.countKnown(), 20000u);
  EXPECT_EQ(incremental.countKnown(), full.countKnown());
  EXPECT_TRUE(
      ((incremental.data() == full.data()) || (incremental.data().isNaN() && full.data().isNaN()))
          .all());
}

TEST(GlobalMapOnline, SavedMapsKeepTheMeasuredHeightsAndStayOctomapFiles) {
  GlobalMap map(0.05);
  integrate(map, measure(floorWith({kBox})));
  const HeightGrid before = map.heightRaster(kGrid, kMinZ, kMaxZ);
  const auto dir = std::filesystem::temp_directory_path() / "predmap_test_global_map_online";
  std::filesystem::create_directories(dir);
  for (const char* name : {"m.bt", "m.ot"}) {
    const std::string path = (dir / name).string();
    map.save(path);
    GlobalMap back = GlobalMap::load(path);
    const HeightGrid& r = back.heightRaster(kGrid, kMinZ, kMaxZ);
    EXPECT_TRUE(((r.data() == before.data()) || (r.data().isNaN() && before.data().isNaN())).all())
        << name;
  }
  // OctoMap's own reader takes the file as it is (it stops before our block).
  octomap::OcTree plain(0.1);
  ASSERT_TRUE(plain.readBinary((dir / "m.bt").string()));
  EXPECT_EQ(plain.size(), map.size());
  // A truncated or corrupt height block is an error naming the file.
  const std::string bt = (dir / "m.bt").string(), cut = (dir / "cut.bt").string();
  std::string bytes;
  {
    std::ifstream in(bt, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(cut, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 5));
  }
  try {
    GlobalMap::load(cut);
    FAIL() << "a truncated height block was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.bt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  {
    std::string bad = bytes;
    const std::size_t tag = bad.rfind("predmap-surface-heights 3 ");
    ASSERT_NE(tag, std::string::npos);
    const std::size_t first = bad.find('\n', tag) + 1;
    const float wrong = 7.f;  // the first record's height, far outside its voxel
    std::memcpy(&bad[first + 6], &wrong, sizeof wrong);
    std::ofstream(cut, std::ios::binary)
        .write(bad.data(), static_cast<std::streamsize>(bad.size()));
  }
  EXPECT_THROW(GlobalMap::load(cut), Error);
  {
    // A record whose every sub-cell is unseen (a voxel no measurement reached).
    std::string bad = bytes;
    const std::size_t first = bad.find('\n', bad.rfind("predmap-surface-heights 3 ")) + 1;
    const std::uint64_t all = ~std::uint64_t{0};
    std::memcpy(&bad[first + 24], &all, sizeof all);
    std::ofstream(cut, std::ios::binary)
        .write(bad.data(), static_cast<std::streamsize>(bad.size()));
  }
  EXPECT_THROW(GlobalMap::load(cut), Error);
}

// Files of the first versions of the height block still load: version 1's voxels (no
// Surface::beside) cover their whole columns, as they did then; version 2's (no
// Surface::unseen) every cell that was not measured below them.
TEST(GlobalMapOnline, MapsSavedBeforeSubCellsLoadWithWholeColumns) {
  GlobalMap map(0.05);
  integrate(
      map,
      measure(floorWith({sim::Primitive::box({2.185f, 0.285f, 0.15f}, {0.34f, 0.34f, 0.3f})})));
  const HeightGrid now = map.heightRaster(kGrid, kMinZ, kMaxZ);
  const auto dir = std::filesystem::temp_directory_path() / "predmap_test_global_map_online";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "v3.bt").string();
  map.save(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // The same block in versions 1 and 2: the first 11 and 24 bytes of version 3's 32-byte
  // records (2 added the surface measured beside a voxel: its sub-cells, height and sample
  // count; 3 the sub-cells no measurement reached).
  const std::size_t tag = bytes.rfind("predmap-surface-heights 3 ");
  ASSERT_NE(tag, std::string::npos);
  const std::size_t first = bytes.find('\n', tag) + 1;
  for (const int version : {1, 2}) {
    SCOPED_TRACE("version " + std::to_string(version));
    const std::size_t record = version == 1 ? 11 : 24;
    std::string older = bytes.substr(0, tag) + "predmap-surface-heights " +
                        std::to_string(version) + " " + bytes.substr(tag + 26, first - tag - 26);
    for (std::size_t at = first; at + 32 <= bytes.size(); at += 32)
      older += bytes.substr(at, record);
    const std::string old = (dir / ("v" + std::to_string(version) + ".bt")).string();
    std::ofstream(old, std::ios::binary)
        .write(older.data(), static_cast<std::streamsize>(older.size()));
    GlobalMap back = GlobalMap::load(old);
    const HeightGrid& then = back.heightRaster(kGrid, kMinZ, kMaxZ);
    // The same raster, but that the voxels show their height where nothing was measured
    // (the box's shadow, the floor's cells past the view's border) and, in version 1, the
    // box's edge columns on the floor beside it (and on its sides' cells, measured between
    // floor and top) too.
    std::size_t grown = 0, below = 0;
    for (std::size_t i = 0; i < now.size(); ++i) {
      const float a = now.data().data()[i], b = then.data().data()[i];
      if (a == b || (std::isnan(a) && std::isnan(b))) continue;
      EXPECT_TRUE(std::isnan(a) ? !std::isnan(b) : version == 1 && a < b - 0.1f && b > 0.25f)
          << "cell " << i << ": " << a << " against " << b;
      ++grown;
      below += !std::isnan(a);
    }
    EXPECT_GT(grown, 0u);
    if (version == 1) {
      EXPECT_GT(below, 0u);
    }
  }
}

TEST(GlobalMapOnline, BadInputIsAnError) {
  GlobalMap map(0.05);
  const HeightGrid h = measure(floorWith({}));
  GlobalMap::Integration p;
  EXPECT_THROW(map.integrateHeights(h, nullptr, Eigen::Vector3f(NAN, 0, 1), kMinZ, kMaxZ, p),
               Error);
  EXPECT_THROW(map.integrateHeights(h, nullptr, kCamera.translation(), -INFINITY, kMaxZ, p), Error);
  EXPECT_THROW(map.integrateHeights(h, nullptr, kCamera.translation(), 1.f, 0.f, p), Error);
  const MaskGrid other(GridGeometry(Position(0, 0), 0.02f, 10, 10), 0);
  EXPECT_THROW(map.integrateHeights(h, &other, kCamera.translation(), kMinZ, kMaxZ, p), Error);
  p.clear_margin = -1.f;
  EXPECT_THROW(map.integrateHeights(h, nullptr, kCamera.translation(), kMinZ, kMaxZ, p), Error);
  p = GlobalMap::Integration();
  for (const int bad : {-1, 10}) {
    p.min_support = bad;
    EXPECT_THROW(map.integrateHeights(h, nullptr, kCamera.translation(), kMinZ, kMaxZ, p), Error);
  }
  EXPECT_EQ(map.size(), 0u) << "nothing was integrated";
  GlobalMap::Occupancy o;
  o.prob_miss = 0.6;
  EXPECT_THROW(map.setOccupancy(o), Error);
}

// fig5 through the Pipeline, camera noise as in pcd/fig5: the two sliding boxes and the
// ball never enter the map on their paths; the boxes, once at rest, do.
TEST(PipelineOnlineMap, MovingObjectsStayOutAndRestingOnesJoin) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  PipelineConfig config;
  config.grid = sc.grid;
  Pipeline pipeline(config);
  predmap_test::runCamera(pipeline, sc, 45, 15.0, 0.002f);
  ASSERT_TRUE(pipeline.globalMap()) << "the pipeline started a map";
  EXPECT_EQ(pipeline.integratedFrames(), 23u);
  const HeightGrid& r =
      pipeline.globalMap()->heightRaster(sc.grid, config.height_band_min, config.height_band_max);
  const auto at = [&](float x, float y) {
    Index i = Index::Zero();
    EXPECT_TRUE(sc.grid.index(Position(x, y), i));
    return r(i);
  };
  // Box 3 slid from y = 0.4 to rest at y = 0.155 (0.2 m high): where it started is floor.
  EXPECT_NEAR(at(2.0f, 0.5f), 0.f, 0.02f);
  EXPECT_NEAR(at(2.0f, 0.15f), 0.2f, 0.02f) << "at rest, it joined the map";
  // The ball rolls on for the whole run: its path is floor or unknown, never an obstacle.
  for (const double t : {0.3, 0.8, 1.3, 1.8, 2.5}) {
    const Eigen::Vector3f p = sim.sceneAt(t).objects[5].position;
    const float h = at(p.x(), p.y());
    EXPECT_TRUE(std::isnan(h) || std::abs(h) < 0.02f) << "t = " << t << ": " << h;
  }
}

// The oncoming ball rolls toward the camera at 0.6 m/s: the floor it leaves lies in its
// own shadow and is never seen again, so a ball taken into the map in its first frames
// (a track of three frames that has moved 4 cm looks static) would stay there and be
// pasted back by shadow filling, growing the detected ball to 2.5 times its size. New
// static tracks are only integrated once confirmed (config.mapping.confirm_static).
TEST(PipelineOnlineMap, ABallRollingIntoItsOwnShadowNeverEntersTheMap) {
  const sim::Scenario sc = sim::oncomingScenario();
  const sim::Simulation sim(sc.scene);
  PipelineConfig config;
  config.grid = sc.grid;
  Pipeline pipeline(config);
  predmap_test::runCamera(pipeline, sc, 30, 30.0, 0.002f);
  const HeightGrid& r =
      pipeline.globalMap()->heightRaster(sc.grid, config.height_band_min, config.height_band_max);
  for (const double t : {0.0, 0.2, 0.4, 0.6}) {
    const Eigen::Vector3f p = sim.sceneAt(t).objects[1].position;
    Index i = Index::Zero();
    ASSERT_TRUE(sc.grid.index(p.head<2>(), i));
    EXPECT_TRUE(std::isnan(r(i)) || std::abs(r(i)) < 0.02f) << "t = " << t << ": " << r(i);
  }
  ASSERT_FALSE(pipeline.objects().empty());
  const float ball_area = static_cast<float>(M_PI * 0.15 * 0.15);
  for (const Object& o : pipeline.objects()) {
    if (o.centroid.x() > 2.5f) {
      EXPECT_LT(o.area, 1.4f * ball_area) << "the ball, without its past positions";
    }
  }
  config.mapping.confirm_static = -1.0;
  EXPECT_THROW(Pipeline bad(config), Error);
}

TEST(PipelineOnlineMap, APoseJumpIsNotIntegrated) {
  const sim::Scenario sc = sim::fig5Scenario();
  PipelineConfig config;
  config.grid = sc.grid;
  config.mapping.every = 1;
  Pipeline pipeline(config);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  sim::DepthCamera().render(sim::staticPart(sc.scene), sc.camera_pose, *cloud);
  Eigen::Isometry3f jumped = sc.camera_pose;
  jumped.translation().y() += 1.5f;
  Eigen::Isometry3f turned = sc.camera_pose;
  turned.linear() =
      Eigen::AngleAxisf(0.6f, Eigen::Vector3f::UnitZ()).toRotationMatrix() * turned.linear();
  const std::vector<Eigen::Isometry3f> poses = {
      sc.camera_pose, sc.camera_pose, jumped, sc.camera_pose, sc.camera_pose, turned, turned};
  std::vector<std::uint64_t> revisions;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    pipeline.update<pcl::PointXYZ>(cloud, poses[f], 0.1 * f);
    revisions.push_back(pipeline.globalMap() ? pipeline.globalMap()->revision() : 0);
  }
  // Frames 2 and 3 moved 1.5 m from their predecessors, frame 5 turned 34 degrees: not
  // integrated. Frame 6 agrees with frame 5: integrated (a relocalized robot maps on).
  EXPECT_EQ(pipeline.jumpedFrames(), 3u);
  EXPECT_EQ(pipeline.integratedFrames(), 4u);
  EXPECT_EQ(revisions[2], revisions[1]);
  EXPECT_EQ(revisions[3], revisions[1]);
  EXPECT_GT(revisions[4], revisions[3]);
  EXPECT_EQ(revisions[5], revisions[4]);
  EXPECT_GT(revisions[6], revisions[5]);
}

TEST(PipelineOnlineMap, MapsWhoseVoxelsDoNotFitTheGridAreRejected) {
  PipelineConfig config;  // 2 cm cells
  Pipeline pipeline(config);
  EXPECT_THROW(pipeline.setGlobalMap(std::make_shared<GlobalMap>(0.25)), Error);
  EXPECT_THROW(pipeline.setGlobalMap(std::make_shared<GlobalMap>(0.004)), Error);
  EXPECT_FALSE(pipeline.globalMap());
  EXPECT_NO_THROW(pipeline.setGlobalMap(std::make_shared<GlobalMap>(0.08)));
  config.mapping.resolution = 1.0;
  EXPECT_THROW(Pipeline{config}, Error);
  config.mapping.resolution = 0.05;
  config.mapping.every = 0;
  EXPECT_THROW(Pipeline{config}, Error);
  config.mapping.every = 1;
  config.mapping.occupancy.clamp_max = 0.1;
  EXPECT_THROW(Pipeline{config}, Error);
}
