// ObjectSplitting: detections that cover two tracks' predicted footprints, and touching
// objects through the whole pipeline on both input paths.
#include <predmap/common/error.h>
#include <predmap/tracking/object_splitting.h>

#include <gtest/gtest.h>

#include <iostream>

#include "eval/camera_path.h"
#include "eval/tracking_score.h"

using namespace predmap;

namespace {

const GridGeometry kGrid(Position(0.5f, -2.f), 0.02f, 200, 200);
const float kTopTolerance = ObjectDetection::Parameters().flat_top_tolerance;

// A w x h block of cells with its top-left cell at (r0, c0), heights h.
Object block(int r0, int c0, int rows, int cols, float height) {
  Object o;
  o.cell = Index(r0 + rows / 2, c0 + cols / 2);
  Eigen::Vector2f sum = Eigen::Vector2f::Zero();
  for (int r = r0; r < r0 + rows; ++r)
    for (int c = c0; c < c0 + cols; ++c) {
      o.cells.push_back({r - o.cell.row, c - o.cell.col, height});
      sum += kGrid.cellCentre(Index(r, c));
    }
  sum /= static_cast<float>(o.cells.size());
  o.centroid = Eigen::Vector3f(sum.x(), sum.y(), height);
  o.min = kGrid.cellCentre(Index(r0, c0));
  o.max = kGrid.cellCentre(Index(r0 + rows - 1, c0 + cols - 1));
  o.height = height;
  o.area = o.cells.size() * 0.0004f;
  return o;
}

// One object made of several blocks (as detection gives touching objects).
Object merged(const std::vector<Object>& parts) {
  Object o = parts[0];
  for (std::size_t k = 1; k < parts.size(); ++k)
    for (const Object::Cell& c : parts[k].cells)
      o.cells.push_back(
          {parts[k].cell.row + c.dr - o.cell.row, parts[k].cell.col + c.dc - o.cell.col, c.h});
  for (const Object& p : parts) {
    o.min = o.min.cwiseMin(p.min);
    o.max = o.max.cwiseMax(p.max);
    o.height = std::max(o.height, p.height);
  }
  return o;
}

// A track detected in `frames` frames, the last `whole` of them not cut by the image border
// (all of them by default).
Track track(int id, const Object& last, int frames, int unseen = 0, int whole = -1) {
  Track t;
  t.id = id;
  t.last = last;
  t.unseen = unseen;
  for (int k = 0; k < frames; ++k) t.history.push_back({k / 30.0, last.centroid.head<2>()});
  t.detections = frames;
  t.whole_detections = whole < 0 ? frames : whole;
  for (int k = 0; k < frames - t.whole_detections; ++k) t.history[k].partial = true;
  return t;
}

}  // namespace

TEST(ObjectSplitting, ADetectionOverTwoTracksIsSplitBetweenThem) {
  const Object box = block(100, 60, 20, 25, 0.1f), ball = block(105, 86, 12, 12, 0.3f);
  const std::vector<Track> tracks = {track(1, box, 12), track(2, ball, 12)};
  std::vector<Object> objects = {merged({box, ball})};
  ObjectSplitting splitting;
  EXPECT_EQ(splitting.split(kGrid, tracks, 0.5, kTopTolerance, objects), 1u);
  ASSERT_EQ(objects.size(), 2u);
  for (const Object& o : objects) {
    const Object& truth = o.height > 0.2f ? ball : box;
    EXPECT_EQ(o.cells.size(), truth.cells.size());
    EXPECT_LT((o.centroid - truth.centroid).norm(), 1e-4f);
    EXPECT_FLOAT_EQ(o.height, truth.height);
  }
}

// The cells between two footprints (the tracks' last detections did not reach them) go to
// the nearer one; a track that has moved is looked for where its model puts it.
TEST(ObjectSplitting, CellsOutsideTheFootprintsGoToTheNearest) {
  const Object left = block(100, 60, 10, 10, 0.2f), right = block(100, 80, 10, 10, 0.2f);
  const std::vector<Track> tracks = {track(1, left, 12), track(2, right, 12)};
  std::vector<Object> objects = {block(100, 60, 10, 30, 0.2f)};  // a bridge of 10 columns
  ObjectSplitting().split(kGrid, tracks, 0.5, kTopTolerance, objects);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].cells.size() + objects[1].cells.size(), 300u);
  EXPECT_EQ(objects[0].cells.size(), 150u) << "the bridge is cut down its middle";
}

// Young tracks (a fragment of one object split off by noise), tracks not seen lately and
// objects that cover only one footprint are left alone.
TEST(ObjectSplitting, OnlyEstablishedTracksClaimAShare) {
  const Object a = block(100, 60, 20, 20, 0.2f), b = block(100, 81, 10, 10, 0.2f);
  const Object whole = merged({a, b});
  for (const auto& tracks :
       {std::vector<Track>{track(1, a, 12), track(2, b, 3)},
        std::vector<Track>{track(1, a, 12), track(2, b, 12, 3)},
        std::vector<Track>{track(1, a, 12), track(2, block(150, 150, 10, 10, 0.2f), 12)}}) {
    std::vector<Object> objects = {whole};
    EXPECT_EQ(ObjectSplitting().split(kGrid, tracks, 0.5, kTopTolerance, objects), 0u);
    EXPECT_EQ(objects.size(), 1u);
    EXPECT_EQ(objects[0].cells.size(), whole.cells.size());
  }
  ObjectSplitting::Parameters p;
  p.min_cover = 0.f;
  EXPECT_THROW(ObjectSplitting bad(p), Error);
  p = ObjectSplitting::Parameters();
  p.min_frames = 0;
  EXPECT_THROW(ObjectSplitting bad(p), Error);
  std::vector<Object> none;
  EXPECT_THROW(ObjectSplitting().split(kGrid, {}, 0.5, NAN, none), Error);
}

// Two pieces of one box entering the image across its border (its near face and its side)
// are two detections and so two tracks for as long as it is cut; once in view whole it is
// one detection. Tracks never seen whole (min_frames times) do not split it: one of them
// takes it, the other ends, instead of one box kept as two objects for good. A track seen
// whole is an object of its own, and the rest of the detection another's: split.
TEST(ObjectSplitting, TracksOfPiecesCutByTheImageBorderDoNotSplitTheWholeObject) {
  const Object face = block(100, 60, 20, 6, 0.2f), side = block(100, 66, 6, 14, 0.2f);
  const Object whole = block(100, 60, 20, 20, 0.2f);
  const auto splits = [&](int face_whole, int side_whole) {
    const std::vector<Track> tracks = {track(1, face, 20, 0, face_whole),
                                       track(2, side, 20, 0, side_whole)};
    std::vector<Object> objects = {whole};
    const std::size_t n = ObjectSplitting().split(kGrid, tracks, 0.5, kTopTolerance, objects);
    EXPECT_EQ(objects.size(), n + 1);
    return n;
  };
  EXPECT_EQ(splits(0, 0), 0u);
  EXPECT_EQ(splits(9, 9), 0u);
  EXPECT_EQ(splits(10, 0), 1u);
  EXPECT_EQ(splits(0, 10), 1u);
  EXPECT_EQ(splits(10, 10), 1u);
}

namespace {

// A box slides past a static box along its side, 1 cm apart, and goes on: the two touch in
// the height map for about half a second.
sim::Scenario slidingPast() {
  sim::Scenario sc = sim::fig5Scenario();
  sc.name = "sliding past";
  sc.scene.objects.clear();
  sc.scene.objects.push_back(sim::Primitive::box({2.5f, 0.f, 0.1f}, {0.4f, 0.4f, 0.2f}));
  sim::Primitive box = sim::Primitive::box({2.14f, -1.2f, 0.075f}, {0.3f, 0.3f, 0.15f});
  box.motion = sim::Motion::sliding({0.f, 1.5f}, 0.05f);
  sc.scene.objects.push_back(box);
  return sc;
}

predmap_eval::TrackingScore score(const sim::Scenario& sc, predmap_eval::InputPath path,
                                  double seconds, bool splitting) {
  PipelineConfig c;
  c.splitting.enabled = splitting;
  predmap_eval::ScenarioRun run(sc, path, 0.002f, c);
  predmap_eval::TrackingScorer scorer;
  for (int k = 0; k <= static_cast<int>(seconds * 30); ++k) {
    run.step(k / 30.0, static_cast<std::uint32_t>(k + 1));
    scorer.frame(run.truth().labels, run.visibleCells(), run.pipeline().objects(),
                 run.pipeline().tracker());
  }
  return scorer.score();
}

}  // namespace

// Touching and parting, on both paths: no identity switch, nothing lost; without the
// splitting the two are one detection while they touch.
TEST(ObjectSplitting, TouchingObjectsKeepTheirIdsOnBothPaths) {
  for (const auto path : {predmap_eval::InputPath::TopView, predmap_eval::InputPath::Camera}) {
    const predmap_eval::TrackingScore with = score(slidingPast(), path, 2.0, true);
    const predmap_eval::TrackingScore without = score(slidingPast(), path, 2.0, false);
    std::cout << predmap_eval::pathName(path) << ": MOTA " << with.mota() << " (" << with.misses
              << " misses, " << with.false_positives << " false positives, " << with.switches
              << " switches); without splitting " << without.mota() << " (" << without.misses
              << " misses, " << without.switches << " switches)\n";
    EXPECT_EQ(with.switches, 0) << predmap_eval::pathName(path);
    EXPECT_GE(with.mota(), 0.98) << predmap_eval::pathName(path);
    EXPECT_GT(without.misses + without.switches, with.misses + with.switches)
        << predmap_eval::pathName(path);
  }
  // The oncoming ball rolls past the flat box 5 cm from its edge, through the camera.
  const predmap_eval::TrackingScore oncoming =
      score(sim::oncomingScenario(), predmap_eval::InputPath::Camera, 4.0, true);
  EXPECT_EQ(oncoming.switches, 0);
  EXPECT_GE(oncoming.mota(), 0.99);
}

// The walk preset through its head camera, the robot walking and the grid following it (as
// `predmap_process --follow` runs predmap_sim's walk): the box that slides in from the right
// enters the image across its far border and is seen in two pieces (its near face and its
// side, one cell wide) for 20 frames. Once it is seen whole, the two pieces' tracks do not
// split it (before: 133 false positives, the box kept as two objects for good; then 28), and
// the two faces, which the median leaves touching only at a corner beside the box's unseen
// top, are one object (ObjectDetection::diagonalBridge; now 7, MOTA 0.943 -> 0.970).
TEST(ObjectSplitting, ABoxEnteringTheWalkingCamerasViewInPiecesIsOneObject) {
  const sim::Scenario sc = sim::walkScenario();
  PipelineConfig c;
  c.follow.enabled = true;
  predmap_eval::ScenarioRun run(sc, predmap_eval::InputPath::Camera, 0.f, c);
  predmap_eval::TrackingScorer scorer;
  for (int k = 0; k <= 12 * 15; ++k) {
    run.setCameraPose(sc.cameraPoseAt(k / 15.0));
    run.step(k / 15.0, static_cast<std::uint32_t>(k + 1));
    scorer.frame(run.truth().labels, run.visibleCells(), run.pipeline().objects(),
                 run.pipeline().tracker());
  }
  const predmap_eval::TrackingScore s = scorer.score();
  std::cout << "walking camera: MOTA " << s.mota() << " (" << s.misses << " misses, "
            << s.false_positives << " false positives, " << s.switches << " switches)\n";
  EXPECT_LE(s.false_positives, 20);
  EXPECT_GE(s.mota(), 0.95);
}
