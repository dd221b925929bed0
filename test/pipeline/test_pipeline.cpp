// Pipeline: a whole cycle from clouds of the simulated depth camera, bad input, stage
// times, and the snapshot model (old snapshots stay valid and unchanged).
#include <predmap/common/error.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/static_map.h>
#include <predmap/sim/top_view.h>

#include <pcl/common/io.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

using namespace predmap;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::ConstPtr render(const sim::Scenario& sc, double t) {
  auto cloud = std::make_shared<Cloud>();
  sim::DepthCamera().render(sim::Simulation(sc.scene).sceneAt(t), sc.camera_pose, *cloud);
  return cloud;
}

PipelineConfig configFor(const sim::Scenario& sc) {
  PipelineConfig c;
  c.grid = sc.grid;
  return c;
}

}  // namespace

TEST(Pipeline, Fig5CloudsToPredictionMapsWithShadowFilling) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(configFor(sc));
  pipeline.setGlobalMap(
      std::make_shared<GlobalMap>(sim::buildStaticMap(sc.scene, {sc.camera_pose})));
  PredictionMapSet::ConstPtr set;
  for (int f = 0; f < 12; ++f) {
    const std::size_t integrated = pipeline.integratedFrames();
    set = pipeline.update<pcl::PointXYZ>(render(sc, f / 30.0), sc.camera_pose, f / 30.0);
    // Every stage ran and was timed; mapping exactly in the frames that were integrated
    // (every second cloud by default), and the total is the stages' sum.
    const StageTimes& t = pipeline.timings();
    for (const double ms : {t.projection, t.median, t.shadow_filling, t.hole_filling, t.normals,
                            t.segmentation, t.detection, t.tracking, t.prediction})
      EXPECT_GT(ms, 0.0) << "frame " << f;
    const bool mapped = pipeline.integratedFrames() == integrated + 1;
    EXPECT_EQ(mapped, f % 2 == 0) << "frame " << f;
    if (mapped)
      EXPECT_GT(t.mapping, 0.0) << "frame " << f;
    else
      EXPECT_EQ(t.mapping, 0.0) << "frame " << f;
    EXPECT_NEAR(t.total,
                t.projection + t.median + t.shadow_filling + t.hole_filling + t.normals +
                    t.segmentation + t.detection + t.tracking + t.prediction + t.mapping,
                1e-9);
  }
  EXPECT_EQ(pipeline.integratedFrames(), 6u);
  ASSERT_TRUE(set);
  EXPECT_EQ(set, pipeline.latest());
  EXPECT_EQ(set->mapCount(), 21);
  EXPECT_DOUBLE_EQ(set->stamp(), 11 / 30.0);
  EXPECT_EQ(set->predictedTracks(), 3u);  // the three moving objects
  // The tall box's shadow was filled from the global map.
  EXPECT_GT((pipeline.filledCells().data() != 0).count(), 100);
}

// Issue 13 item 4: a ball rolling into the image at its side is flagged at_view_edge while
// the border cuts it and not once it is in view, and its track's fit leaves the cut frames
// out, whose centroid runs faster than the ball as more of it comes into view. An
// unorganized cloud (no image) and a top view flag nothing.
TEST(Pipeline, ObjectsCutByTheImageBorderAreFlaggedAndLeftOutOfTheFit) {
  sim::Scenario sc = sim::fig5Scenario();
  sc.scene.objects.clear();
  sim::Primitive ball = sim::Primitive::sphere({1.7f, -1.6f, 0.15f}, 0.15f);
  ball.motion = sim::Motion::rolling({0.f, 0.6f}, 0.002f);
  sc.scene.objects.push_back(ball);
  const sim::Simulation sim(sc.scene);
  const auto run = [&](int view_edge_pixels, std::vector<int>* flags) {
    PipelineConfig c = configFor(sc);
    c.view_edge_pixels = view_edge_pixels;
    Pipeline pipeline(c);
    for (int f = 0; f < 45; ++f) {
      pipeline.update<pcl::PointXYZ>(render(sc, f / 30.0), sc.camera_pose, f / 30.0);
      if (!flags) continue;
      if (pipeline.objects().size() != 1u) {
        flags->push_back(-1);  // not seen (yet), or not as one object
        continue;
      }
      flags->push_back(pipeline.objects()[0].at_view_edge ? 1 : 0);
    }
    const int track = pipeline.tracker().objectTracks().at(0);
    const MotionModel& m = pipeline.tracker().tracks().at(static_cast<std::size_t>(track)).model;
    return (m.velocity(44 / 30.0) - sim.state(0, 44 / 30.0).velocity).norm();
  };
  std::vector<int> flags;
  const float error = run(2, &flags);
  const auto first_seen = std::find_if(flags.begin(), flags.end(), [](int v) { return v >= 0; });
  ASSERT_NE(first_seen, flags.end());
  EXPECT_EQ(*first_seen, 1) << "the ball enters the image cut by its border";
  EXPECT_TRUE(std::all_of(flags.end() - 15, flags.end(), [](int v) { return v == 0; }))
      << "the ball is in view for the last 0.5 s";
  const float blind_error = run(0, nullptr);
  EXPECT_LT(error, 0.05f);
  EXPECT_LT(error, blind_error);
  std::cout << "speed error " << error << " m/s (" << blind_error << " without the flag)\n";

  // Unorganized, the same points flag nothing; nor does a top view (the ball is inside the
  // grid: its border cuts nothing).
  Pipeline pipeline(configFor(sc));
  auto flat = std::make_shared<Cloud>(*render(sc, 0.5));
  flat->width = static_cast<std::uint32_t>(flat->size()), flat->height = 1;
  pipeline.update<pcl::PointXYZ>(flat, sc.camera_pose, 0.5);
  ASSERT_FALSE(pipeline.objects().empty());
  for (const Object& o : pipeline.objects()) EXPECT_FALSE(o.at_view_edge);
  pipeline.update(sim::renderTopView(sim.sceneAt(0.6), sc.grid).heights, 0.6);
  for (const Object& o : pipeline.objects()) EXPECT_FALSE(o.at_view_edge);
  PipelineConfig bad = configFor(sc);
  bad.view_edge_pixels = -1;
  EXPECT_THROW(Pipeline p(bad), Error);
  bad = configFor(sc);
  for (const float noise : {-0.001f, 2.f, std::nanf("")}) {
    bad.depth_smoothing = noise;
    EXPECT_THROW(Pipeline p(bad), Error) << noise;
  }
}

// A head turning past standing boxes (the bundled survey: the camera circles the grid once
// in 72 frames at 15 fps, 75 degrees a second): a box cut by the border has a centroid that
// moves with the border as more of it comes into view (12 cm over 2 s for fig5's far box),
// but its far faces stand still, so no track is dynamic. Before the far-reach test the far
// box was dynamic in 21 of the 72 frames.
TEST(Pipeline, ATurningHeadDoesNotMoveStandingBoxes) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Scene still = sim::surveyScene(sc);
  sim::DepthCamera camera(sim::CameraIntrinsics::qvga());
  PipelineConfig config = configFor(sc);
  config.depth_smoothing = 0.f;  // noise-free clouds
  Pipeline pipeline(config);
  int cut_frames = 0, dynamic_frames = 0;
  for (int f = 0; f < 72; ++f) {
    sim::DepthNoise noise;  // the survey's: predmap_sim --qvga --noise 0.002 --quantize 0.001
    noise.sigma_quadratic = 0.002f;
    noise.quantization = 0.001f;
    noise.seed = 7919u + static_cast<std::uint32_t>(f);
    camera.setNoise(noise);
    auto cloud = std::make_shared<Cloud>();
    const Eigen::Isometry3f pose = sim::surveyPoseAt(sc, f / 72.0);
    camera.render(still, pose, *cloud);
    pipeline.update<pcl::PointXYZ>(cloud, pose, f / 15.0);
    cut_frames += std::any_of(pipeline.objects().begin(), pipeline.objects().end(),
                              [](const Object& o) { return o.at_view_edge; });
    dynamic_frames +=
        std::any_of(pipeline.tracker().tracks().begin(), pipeline.tracker().tracks().end(),
                    [](const Track& t) { return t.model.dynamic(); });
  }
  EXPECT_GE(cut_frames, 30) << "the border cuts a box for a good part of the turn";
  EXPECT_EQ(dynamic_frames, 0);
}

TEST(Pipeline, OtherPointTypesGoThroughTheSamePath) {
  const sim::Scenario sc = sim::fig5Scenario();
  const Cloud::ConstPtr xyz = render(sc, 0.0);
  auto rgb = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  pcl::copyPointCloud(*xyz, *rgb);
  Pipeline a(configFor(sc)), b(configFor(sc));
  a.update<pcl::PointXYZ>(xyz, sc.camera_pose, 1.0);
  b.update<pcl::PointXYZRGB>(rgb, sc.camera_pose, 1.0);
  EXPECT_TRUE((a.heights().data() == b.heights().data() ||
               (a.heights().data().isNaN() && b.heights().data().isNaN()))
                  .all());
}

TEST(Pipeline, OldSnapshotsStayValidAndUnchanged) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(configFor(sc));
  const sim::Simulation sim(sc.scene);
  PredictionMapSet::ConstPtr first;
  for (int f = 0; f < 10; ++f)
    first = pipeline.update(sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights, f / 30.0);
  HeightGrid before;
  first->materialize(10, &before, nullptr, nullptr);
  const double stamp = first->stamp();
  for (int f = 10; f < 40; ++f)
    pipeline.update(sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights, f / 30.0);
  HeightGrid after;
  first->materialize(10, &after, nullptr, nullptr);
  EXPECT_EQ(first->stamp(), stamp);
  EXPECT_TRUE(
      ((before.data() == after.data()) || (before.data().isNaN() && after.data().isNaN())).all());
  EXPECT_NE(pipeline.latest(), first);
}

TEST(Pipeline, RejectsBadInputAndKeepsItsState) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(configFor(sc));
  const Cloud::ConstPtr cloud = render(sc, 0.0);
  const auto good = pipeline.update<pcl::PointXYZ>(cloud, sc.camera_pose, 1.0);
  const HeightGrid raw_before = pipeline.rawHeights();
  EXPECT_THROW(pipeline.update<pcl::PointXYZ>(cloud, sc.camera_pose, 1.0), Error);  // same stamp
  EXPECT_THROW(pipeline.update<pcl::PointXYZ>(cloud, sc.camera_pose, 0.5), Error);  // backwards
  EXPECT_THROW(pipeline.update<pcl::PointXYZ>(cloud, sc.camera_pose, NAN), Error);
  EXPECT_THROW(pipeline.update<pcl::PointXYZ>(nullptr, sc.camera_pose, 2.0), Error);
  EXPECT_THROW(pipeline.update<pcl::PointXYZ>(std::make_shared<Cloud>(), sc.camera_pose, 2.0),
               Error);
  auto nan_cloud = std::make_shared<Cloud>(*cloud);
  for (auto& p : *nan_cloud) p.x = p.y = p.z = NAN;
  try {
    pipeline.update<pcl::PointXYZ>(nan_cloud, sc.camera_pose, 2.0);
    FAIL() << "a NaN-only cloud was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
  }
  Eigen::Isometry3f bad = sc.camera_pose;
  bad.translation().x() = INFINITY;
  EXPECT_THROW(pipeline.update<pcl::PointXYZ>(cloud, bad, 2.0), Error);
  EXPECT_THROW(pipeline.update(HeightGrid(GridGeometry(Position(0.f, 0.f), 0.02f, 10, 10)), 2.0),
               Error);
  EXPECT_EQ(pipeline.latest(), good);
  // Nothing of the rejected frames reached the pipeline's state (the NaN-only cloud once
  // overwrote the raw heights before it was rejected).
  const HeightGrid& raw_after = pipeline.rawHeights();
  EXPECT_TRUE(((raw_before.data() == raw_after.data()) ||
               (raw_before.data().isNaN() && raw_after.data().isNaN()))
                  .all());
  EXPECT_EQ(raw_after.countKnown(), raw_before.countKnown());
  EXPECT_NO_THROW(pipeline.update<pcl::PointXYZ>(cloud, sc.camera_pose, 2.0));
  PipelineConfig c = configFor(sc);
  c.height_band_min = 3.f;
  EXPECT_THROW(Pipeline{c}, Error);
  c = configFor(sc);
  c.prediction.maps = -1;
  EXPECT_THROW(Pipeline{c}, Error);
}

TEST(Pipeline, SnapshotPoolReusesItsSlots) {
  SnapshotPool<int> pool;
  pool.acquire() = 1;
  auto a = pool.publish();
  pool.acquire() = 2;
  auto b = pool.publish();
  EXPECT_EQ(pool.slots(), 2u);
  EXPECT_EQ(*a, 1);
  a.reset();  // its slot is free again
  pool.acquire() = 3;
  auto c = pool.publish();
  EXPECT_EQ(pool.slots(), 2u);
  EXPECT_EQ(*b, 2);
  EXPECT_EQ(*c, 3);
  pool.acquire();
  pool.abandon();
  pool.acquire() = 4;
  EXPECT_EQ(pool.slots(), 3u);
  auto d = pool.publish();
  auto copy = d;  // copies share the slot
  d.reset();
  pool.acquire() = 5;
  EXPECT_EQ(pool.slots(), 4u);
  EXPECT_EQ(*copy, 4);
}

TEST(Pipeline, SnapshotsOutliveThePipeline) {
  PredictionMapSet::ConstPtr kept;
  {
    const sim::Scenario sc = sim::fig5Scenario();
    Pipeline pipeline(configFor(sc));
    const sim::Simulation simulation(sc.scene);
    for (int f = 0; f < 3; ++f)
      kept = pipeline.update(sim::renderTopView(simulation.sceneAt(f / 30.0), sc.grid).heights,
                             f / 30.0);
  }
  // The pipeline and its pool are gone; the snapshot is not (ASan would see a use after free).
  EXPECT_EQ(kept->mapCount(), 21);
  EXPECT_NEAR(kept->height(Position(1.f, 0.f), kept->stamp()), 0.f, 1e-3f);
  SnapshotPool<std::vector<int>> pool;
  pool.acquire().assign(1000, 7);
  auto held = pool.publish();
  pool.acquire();
  auto other = pool.publish();
  other.reset();
  {
    SnapshotPool<std::vector<int>> moved_out;  // an empty pool dies cleanly too
  }
  EXPECT_EQ(held->size(), 1000u);
}
