// A grid that moves with the robot (PipelineConfig::follow, Pipeline::moveGrid / follow):
// the tracks keep their map positions and ids over the moves, the cells the window enters
// behind the camera's view are filled from the global map, a rejected frame does not move
// the grid, and bad moves are errors.
#include <predmap/common/error.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>

#include "eval/camera_path.h"
#include "eval/tracking_score.h"
#include "test_helpers.h"

using namespace predmap;

namespace {

PipelineConfig following() {
  PipelineConfig c;
  c.follow.enabled = true;
  return c;
}

// The band ahead of the camera where the head camera sees objects whole and well, m: nearer,
// they leave its view (their cells then come from the global map); further, the depth
// noise (4-5 cm at 4.5 m) breaks them up. Tracking through the camera beyond it is issue
// 13's range-aware work, the same on a fixed grid.
constexpr float kNear = 1.0f, kFar = 3.5f;

// Scores the frame's objects whose true centre and detected centroid lie in [x0, x1).
void scoreInBand(const predmap_eval::ScenarioRun& run, float x0, float x1,
                 predmap_eval::TrackingScorer& scorer) {
  const Pipeline& p = run.pipeline();
  std::vector<int> visible = run.visibleCells();
  for (std::size_t i = 0; i < visible.size(); ++i) {
    const float x = run.simulation().sceneAt(p.latest()->stamp()).objects[i].position.x();
    if (x < x0 || x >= x1) visible[i] = 0;
  }
  std::vector<Object> objects;
  std::vector<int> ids;
  for (std::size_t k = 0; k < p.objects().size(); ++k) {
    const float x = p.objects()[k].centroid.x();
    if (x < x0 || x >= x1) continue;
    objects.push_back(p.objects()[k]);
    ids.push_back(p.tracker().tracks()[p.tracker().objectTracks()[k]].id);
  }
  scorer.frame(run.truth().labels, visible, objects, ids);
}

// Known cells of the heights in the grid's rows between x0 and x1 (map frame), as a share.
double knownShare(const HeightGrid& h, float x0, float x1, std::size_t* cells = nullptr) {
  const GridGeometry& g = h.geometry();
  std::size_t n = 0, known = 0;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const float x = g.cellCentre(Index(r, c)).x();
      if (x < x0 || x >= x1) continue;
      ++n;
      known += !std::isnan(h(r, c));
    }
  if (cells) *cells = n;
  return n ? static_cast<double>(known) / n : 0.0;
}

// The walk scenario's 6 m at 15 fps through the simulated head camera, with the grid
// following the camera: it moves every ~0.25 m; every object keeps one id over the moves
// while it is in the band the camera sees well (MOTA there >= 0.9: the false positives are
// objects split in two at the view's near edge, the same on a fixed grid); at the end the
// strip between the robot's feet and the camera's nearest view (0.5-0.61 m ahead: seen only
// from further back) is known from the global map.
TEST(MovingGrid, AWalkOf6mKeepsTheTracksAndFillsWhatTheCameraNoLongerSees) {
  const sim::Scenario sc = sim::walkScenario();
  predmap_eval::ScenarioRun run(sc, predmap_eval::InputPath::Camera, 0.002f, following());
  predmap_eval::TrackingScorer scorer(20, std::getenv("PREDMAP_TEST_VERBOSE") != nullptr);
  std::map<int, int> moves_seen_by_id;  // track id -> grid moves over its life
  const int frames = static_cast<int>(sc.duration * 15.0) + 1;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 15.0;
    run.setCameraPose(sc.cameraPoseAt(t));
    run.step(t, static_cast<std::uint32_t>(f + 1));
    const Pipeline& p = run.pipeline();
    const float x = sc.cameraPoseAt(t).translation().x();
    scoreInBand(run, x + kNear, x + kFar, scorer);
    // The grid stays ahead of the camera: its centre within the margin (plus a cell) of
    // 2.5 m ahead.
    EXPECT_LE((p.grid().centre() - Position(x + 2.5f, 0.f)).norm(), 0.25f + 0.02f) << t;
  }
  const Pipeline& p = run.pipeline();
  const predmap_eval::TrackingScore& s = scorer.score();
  std::cout << "walk: " << p.gridMoves() << " grid moves (" << p.gridOffset().col
            << " cells in x), " << s.gt << " object-frames, " << s.misses << " misses, "
            << s.false_positives << " false positives, " << s.switches
            << " identity switches, MOTA " << s.mota() << "\n";
  EXPECT_GE(p.gridMoves(), 20u);
  EXPECT_NEAR(p.gridOffset().col, 300, 13);  // 6 m of 2 cm cells, to the margin
  EXPECT_EQ(s.switches, 0);
  EXPECT_GE(s.mota(), 0.9);
  EXPECT_GT(s.gt, 500);
  // The robot stands at x = 6: the camera sees the floor from 6.61 m on; the grid starts
  // about 0.5 m ahead (to the margin). The strip 6.5-6.6 m was seen from further back and comes
  // from the global map (all but what no view on the walk saw: the tall box's shadow, the ball that
  // stopped there).
  std::size_t strip = 0, filled = 0;
  const double known = knownShare(p.heights(), 6.5f, 6.6f, &strip);
  const GridGeometry& g = p.grid();
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const float cx = g.cellCentre(Index(r, c)).x();
      filled += cx >= 6.5f && cx < 6.6f && p.filledCells()(r, c);
    }
  std::cout << "strip 6.5-6.6 m: " << strip << " cells, " << 100 * known << "% known, "
            << 100.0 * filled / strip << "% filled from the global map\n";
  EXPECT_GE(known, 0.9);
  EXPECT_GE(filled, strip * 85 / 100);
  // The last snapshot is in the moved grid: its cells are the map positions they say.
  const PredictionMapSet::ConstPtr maps = p.latest();
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->geometry(), p.grid());
}

// Tracks are in map coordinates: a box seen before and after a move of the grid by hand is
// the same track, and its last detection's cells index the same map cells.
TEST(MovingGrid, AMoveKeepsEveryTrackAtItsMapPosition) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  Pipeline p;
  for (int f = 0; f < 5; ++f)
    p.update(sim::renderTopView(sim.sceneAt(f / 30.0), p.grid()).heights, f / 30.0);
  std::map<int, Position> before;  // track id -> its last detection's first cell centre
  for (const Track& t : p.tracker().tracks()) {
    ASSERT_FALSE(t.last.cells.empty());
    const Object::Cell& c = t.last.cells.front();
    before[t.id] = p.grid().cellCentre(t.last.cell + Index(c.dr, c.dc));
  }
  ASSERT_GE(before.size(), 5u);
  p.moveGrid(Index(-7, 13));
  EXPECT_EQ(p.grid().origin().x(), sc.grid.origin().x() + 13 * 0.02f);
  for (const Track& t : p.tracker().tracks()) {
    const Object::Cell& c = t.last.cells.front();
    EXPECT_LT((p.grid().cellCentre(t.last.cell + Index(c.dr, c.dc)) - before[t.id]).norm(), 1e-4f)
        << t.id;
  }
  const std::size_t tracks = p.tracker().tracks().size();
  for (int f = 5; f < 10; ++f)
    p.update(sim::renderTopView(sim.sceneAt(f / 30.0), p.grid()).heights, f / 30.0);
  EXPECT_EQ(p.tracker().tracks().size(), tracks);
  for (const Track& t : p.tracker().tracks()) EXPECT_TRUE(before.count(t.id)) << "new id " << t.id;
  // A top-view grid in the old geometry is now an error naming it.
  EXPECT_THROW(p.update(sim::renderTopView(sim.sceneAt(0.5), sc.grid).heights, 0.5), Error);
  // reset() puts the grid back.
  p.reset();
  EXPECT_EQ(p.grid(), sc.grid);
  EXPECT_EQ(p.gridOffset(), Index::Zero());
}

// A grid that moves on cuts the standing objects it leaves behind: the part of a box still
// in the grid shrinks and its centroid moves on with the grid's border, but its far face
// stands still. Flagged as cut by the grid's border (Object::at_view_edge, with its far
// reaches), the box stays static; before, it was dynamic at half the grid's speed.
TEST(MovingGrid, AStandingBoxTheGridLeavesBehindStaysStatic) {
  sim::Scenario sc = sim::fig5Scenario();
  sc.scene.objects = {sim::Primitive::box({0.8f, 0.5f, 0.15f}, {0.3f, 0.3f, 0.3f})};
  const sim::Simulation sim(sc.scene);
  Pipeline p;
  int cut = 0, dynamic = 0;
  for (int f = 0; f < 30; ++f) {
    if (f >= 3) p.moveGrid(Index(0, 1));  // 2 cm a frame at 15 fps: 0.3 m/s
    p.update(sim::renderTopView(sim.sceneAt(f / 15.0), p.grid()).heights, f / 15.0);
    for (const Object& o : p.objects()) cut += o.at_view_edge;
    for (const Track& t : p.tracker().tracks()) dynamic += t.model.dynamic();
  }
  EXPECT_GE(cut, 10) << "the grid's border cuts the box for 15 frames";
  EXPECT_EQ(dynamic, 0);
}

TEST(MovingGrid, FollowMovesByWholeCellsOnlyBeyondTheMargin) {
  Pipeline p;  // grid centre (2.5, 0): a robot at the origin heading +x
  EXPECT_FALSE(p.follow(Position(0.2f, 0.1f), 0.f));  // 0.22 m off: within the margin
  EXPECT_EQ(p.gridMoves(), 0u);
  EXPECT_TRUE(p.follow(Position(1.f, 0.f), 0.f));
  EXPECT_EQ(p.gridOffset(), Index(0, 50));
  EXPECT_NEAR(p.grid().centre().x(), 3.5f, 1e-4f);
  // Turned left: the grid goes 2.5 m ahead along +y.
  EXPECT_TRUE(p.follow(Position(1.f, 0.f), static_cast<float>(M_PI / 2)));
  EXPECT_NEAR(p.grid().centre().x(), 1.f, 0.011f);
  EXPECT_NEAR(p.grid().centre().y(), 2.5f, 0.011f);
  EXPECT_THROW(p.follow(Position(NAN, 0.f), 0.f), Error);
  EXPECT_THROW(p.follow(Position(0.f, 0.f), INFINITY), Error);
  EXPECT_THROW(p.moveGrid(Index(0, 2000000)), Error);
  PipelineConfig bad;
  bad.follow.margin = -1.f;
  EXPECT_THROW(Pipeline{bad}, Error);
  bad = PipelineConfig();
  bad.follow.ahead = NAN;
  EXPECT_THROW(Pipeline{bad}, Error);
}

// A cloud update that is rejected (NaN only) does not move a following grid; an accepted
// one from a pose 1 m further on does.
TEST(MovingGrid, ARejectedCloudLeavesTheGridWhereItWas) {
  Pipeline p(following());
  auto nan_cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  nan_cloud->push_back(predmap_test::makePoint(NAN, NAN, NAN));
  const Eigen::Isometry3f ahead = sim::DepthCamera::headPose(1.f, 0.f, 1.65f, 0.f, 0.7854f);
  EXPECT_THROW(p.update<pcl::PointXYZ>(nan_cloud, ahead, 0.0), Error);
  EXPECT_EQ(p.gridMoves(), 0u);
  sim::DepthCamera camera;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  camera.render(sim::fig5Scenario().scene, ahead, *cloud);
  p.update<pcl::PointXYZ>(cloud, ahead, 0.1);
  EXPECT_EQ(p.gridOffset(), Index(0, 50));
  EXPECT_EQ(p.heights().geometry(), p.grid());
}

}  // namespace
