// ObjectDetection and ObjectTracker against the simulator's ground truth.
#include <predmap/common/error.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>
#include <predmap/tracking/object_detection.h>
#include <predmap/tracking/object_tracker.h>

#include <gtest/gtest.h>

#include "test_helpers.h"

#include <iostream>
#include <limits>
#include <map>
#include <random>

using namespace predmap;

namespace {

// Median, normals, segmentation and detection of one true height grid.
struct Frontend {
  MedianFilter3x3 median;
  GridNormals normals;
  PlanarSegmentation segmentation;
  ObjectDetection detection;
  HeightGrid filtered;
  NormalGrid n;
  SegmentationResult seg;
  std::vector<Object> objects;
  const std::vector<Object>& run(const HeightGrid& g, double stamp) {
    median.filter(g, filtered);
    normals.compute(filtered, n);
    segmentation.segment(filtered, n, seg);
    detection.detect(filtered, seg, stamp, objects);
    return objects;
  }
};

TEST(ObjectDetection, Fig5ObjectsWithCentroidsAndSizes) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::TopView truth = sim::renderTopView(sc.scene, sc.grid);
  Frontend f;
  const auto& objects = f.run(truth.heights, 0.0);
  ASSERT_EQ(objects.size(), 6u);
  for (std::size_t i = 0; i < sc.scene.objects.size(); ++i) {
    const Eigen::Vector2f p = sc.scene.objects[i].position.head<2>();
    float best = INFINITY;
    const Object* o = nullptr;
    for (const Object& d : objects)
      if ((d.centroid.head<2>() - p).norm() < best)
        best = (d.centroid.head<2>() - p).norm(), o = &d;
    EXPECT_LT(best, 0.02f) << "object " << i;
    EXPECT_NEAR(o->height, sc.scene.objects[i].position.z() + sc.scene.objects[i].halfHeight(),
                0.01f)
        << i;
    EXPECT_FALSE(o->cells.empty());
    // A box's flat top covers most of its cells, a ball's dome few of them.
    if (sc.scene.objects[i].shape == sim::Primitive::Shape::Sphere) {
      EXPECT_LT(o->top_share, 0.45f) << i;
    } else if (sc.scene.objects[i].shape == sim::Primitive::Shape::Box) {
      EXPECT_GT(o->top_share, 0.55f) << i;
    }
  }
  // The flat box, 0.5 m x 0.4 m = 0.2 m^2, plus the one-cell ring of floor cells beside it
  // (1.8 m of outline x 0.02 m = 0.036 m^2, and the corners).
  const Object* flat = nullptr;
  for (const Object& d : objects)
    if ((d.centroid.head<2>() - Eigen::Vector2f(1.6f, -0.6f)).norm() < 0.05f) flat = &d;
  ASSERT_NE(flat, nullptr);
  EXPECT_NEAR(flat->area, 0.2f + 0.036f + 0.0016f, 0.01f);
  EXPECT_EQ(flat->cells.size(), static_cast<std::size_t>(std::lround(flat->area / 0.0004f)));
}

// A ball beside a box with a floor gap of 2-4 cells: the normals' windows make the gap's
// floor non-planar, one segment with both rims, which used to join the two into one
// object. Low cells never connect, so both are found, each with its own size. A few
// centimetres of bump beside the box (below split_height) across a non-planar band stay
// with the box; across floor they are an object of their own.
TEST(ObjectDetection, CloseObjectsStayApartAndLowFringesStayWithTheirObject) {
  sim::Scene scene;
  scene.objects.push_back(sim::Primitive::box({2.f, 0.45f, 0.05f}, {0.7f, 0.5f, 0.1f}));
  for (const float gap : {0.04f, 0.06f, 0.08f}) {
    scene.objects.resize(1);
    scene.objects.push_back(sim::Primitive::sphere({2.f, 0.2f - gap - 0.15f, 0.15f}, 0.15f));
    const GridGeometry grid(Position(0.5f, -2.f), 0.02f, 200, 200);
    for (std::uint32_t seed : {1u, 2u, 3u}) {
      Frontend f;
      const auto& objects = f.run(sim::renderTopView(scene, grid, 0.005f, seed).heights, 0.0);
      ASSERT_EQ(objects.size(), 2u) << "gap " << gap << " seed " << seed;
      for (const Object& o : objects) {
        const bool ball = o.height > 0.2f;
        // Its footprint, plus at most a ring of 3 rim cells (the floor's non-planar edge).
        const float truth = ball ? static_cast<float>(M_PI * 0.15 * 0.15) : 0.35f;
        const float outline = ball ? static_cast<float>(2 * M_PI * 0.15) : 2.4f;
        EXPECT_GT(o.area, 0.9f * truth) << (ball ? "ball" : "box") << " gap " << gap;
        EXPECT_LT(o.area, truth + 0.06f * outline) << (ball ? "ball" : "box") << " gap " << gap;
      }
    }
  }
  // A 4 cm bump 4 cm beyond the box's far side. The two cells of floor between them are
  // floor (on its plane; their steep normals see the box and the bump), so the bump is an
  // obstacle of its own. Where they are one non-planar band with both rims (a depth
  // camera's noisy floor: here the floor keeps its edge cells out), the bump is a fringe
  // of the box and stays with it.
  scene.objects.resize(1);
  scene.objects.push_back(sim::Primitive::box({2.f, 0.79f, 0.02f}, {0.2f, 0.1f, 0.04f}));
  const HeightGrid bump =
      sim::renderTopView(scene, GridGeometry(Position(0.5f, -2.f), 0.02f, 200, 200)).heights;
  Frontend f;
  EXPECT_EQ(f.run(bump, 0.0).size(), 2u);
  PlanarSegmentation::Parameters band;
  band.support_takes_edges = false;
  f.segmentation.setParameters(band);
  ASSERT_EQ(f.run(bump, 0.0).size(), 1u);
  ObjectDetection::Parameters p;
  p.split_height = -0.1f;
  EXPECT_THROW(ObjectDetection bad(p), Error);
}

// The gap scenario's row: a 5 cm x 4 cm bar (a cable guard) between two 0.6 m blocks that
// it touches. The step from the bar to a block keeps them apart: three objects, the bar
// with its own height and footprint (it used to be a fringe of a block, so the bar was
// never an object). A 12 cm step beside a 0.2 m box is no step: one object.
TEST(ObjectDetection, ALowBarAgainstTallBlocksIsAnObjectOfItsOwn) {
  const GridGeometry grid(Position(0.5f, -2.f), 0.02f, 200, 200);
  const sim::Scenario gap = sim::gapScenario();
  sim::Scene row;
  for (const sim::Primitive& p : gap.scene.objects)
    if (p.motion.type == sim::Motion::Type::Static && p.position.y() > 0.f)
      row.objects.push_back(p);
  ASSERT_EQ(row.objects.size(), 3u);
  for (std::uint32_t seed : {0u, 1u, 2u, 3u}) {
    Frontend f;
    const auto& objects =
        f.run(sim::renderTopView(row, grid, seed ? 0.005f : 0.f, seed).heights, 0.0);
    ASSERT_EQ(objects.size(), 3u) << "seed " << seed;
    int bars = 0;
    for (const Object& o : objects) {
      if (o.height > 0.1f) continue;
      ++bars;
      EXPECT_NEAR(o.height, 0.05f, 0.015f) << "seed " << seed;
      EXPECT_NEAR(o.centroid.y(), 0.9f, 0.03f) << "seed " << seed;
      EXPECT_GT(o.area, 0.7f * 0.04f) << "seed " << seed;  // its 0.028 m^2 footprint
      EXPECT_LT(o.area, 0.7f * 0.10f) << "seed " << seed;  // and a cell of rim on each side
    }
    EXPECT_EQ(bars, 1) << "seed " << seed;
  }
  sim::Scene kerb;
  kerb.objects.push_back(sim::Primitive::box({2.f, 0.f, 0.1f}, {0.4f, 0.4f, 0.2f}));
  kerb.objects.push_back(sim::Primitive::box({2.f, 0.3f, 0.03f}, {0.4f, 0.2f, 0.06f}));
  Frontend f;
  EXPECT_EQ(f.run(sim::renderTopView(kerb, grid).heights, 0.0).size(), 1u);
  ObjectDetection::Parameters p;
  p.step_height = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ObjectDetection bad(p), Error);
}

// Two people shoulder to shoulder, as a height map sees them: two 1.75 m columns joined by
// a 1.2 m bridge. Each head rises 0.55 m above the saddle: two objects, each with its own
// head. A bridge at 1.5 m (0.25 m below the heads) or a chair (a 0.45 m seat against a 0.9 m
// back: the seat is no peak) is one object.
TEST(ObjectDetection, TwoPeaksAboveASaddleAreTwoObjects) {
  const GridGeometry grid(Position(0.5f, -2.f), 0.02f, 200, 200);
  const auto pair = [](float bridge) {
    sim::Scene s;
    s.objects.push_back(sim::Primitive::cylinder({2.f, -0.25f, 0.875f}, 0.15f, 1.75f));
    s.objects.push_back(sim::Primitive::cylinder({2.f, 0.25f, 0.875f}, 0.15f, 1.75f));
    s.objects.push_back(sim::Primitive::box({2.f, 0.f, bridge / 2}, {0.2f, 0.3f, bridge}));
    return s;
  };
  for (std::uint32_t seed : {0u, 1u, 2u}) {
    Frontend f;
    const auto& objects =
        f.run(sim::renderTopView(pair(1.2f), grid, seed ? 0.005f : 0.f, seed).heights, 0.0);
    ASSERT_EQ(objects.size(), 2u) << "seed " << seed;
    EXPECT_NEAR(std::abs(objects[0].top_centre.y()), 0.25f, 0.03f);
    EXPECT_NEAR(std::abs(objects[1].top_centre.y()), 0.25f, 0.03f);
    EXPECT_LT(objects[0].top_centre.y() * objects[1].top_centre.y(), 0.f) << "one head each";
  }
  Frontend f;
  EXPECT_EQ(f.run(sim::renderTopView(pair(1.5f), grid).heights, 0.0).size(), 1u);
  sim::Scene chair;
  chair.objects.push_back(sim::Primitive::box({2.f, 0.f, 0.225f}, {0.45f, 0.45f, 0.45f}));
  chair.objects.push_back(sim::Primitive::box({2.25f, 0.f, 0.45f}, {0.05f, 0.45f, 0.9f}));
  EXPECT_EQ(f.run(sim::renderTopView(chair, grid).heights, 0.0).size(), 1u);
  ObjectDetection::Parameters p;
  p.valley_depth = -1.f;
  EXPECT_THROW(ObjectDetection bad(p), Error);
}

TEST(ObjectDetection, NothingOnAnEmptyFloorAndBadParameters) {
  const GridGeometry g(Position(0, 0), 0.02f, 50, 50);
  Frontend f;
  EXPECT_TRUE(f.run(HeightGrid(g, 0.f), 0.0).empty());
  EXPECT_TRUE(f.run(HeightGrid(g), 0.0).empty());  // all unknown
  // Absurd heights (a grid handed in directly): two 1e30 m towers beside each other are
  // found without a bin per centimetre of their height.
  HeightGrid towers(g, 0.f);
  for (int r = 10; r < 20; ++r)
    for (int c = 10; c < 30; ++c) towers(r, c) = c < 20 ? 1e30f : 3e30f;
  EXPECT_FALSE(f.run(towers, 0.0).empty());
  ObjectDetection::Parameters p;
  p.max_area = -1.f;
  EXPECT_THROW(ObjectDetection bad(p), Error);
}

// What a head camera sees of a box at the far border of its view: two faces edge on, one
// cell wide (its near face, 16 cells, and its side, 14 cells falling away), that meet at its
// corner, and its unseen top between them. The 3x3 median rounds the corner off (five of its
// window's eight known cells are floor), so the faces touch only diagonally beside the unseen
// top: one object. Faces a cell apart, or with floor on both sides of the corner (the top
// filled with floor, and no raw heights to say it was unseen), are not joined.
TEST(ObjectDetection, ThinFacesMeetingAtAnUnseenCornerAreOneObject) {
  const GridGeometry g(Position(0.f, 0.f), 0.02f, 50, 50);
  const auto camera = [&](int side_from) {
    HeightGrid raw(g, 0.f);
    for (int r = 10; r <= 25; ++r) raw(r, 20) = 0.13f;                             // near face
    for (int c = side_from; c <= 34; ++c) raw(25, c) = 0.13f - 0.005f * (c - 21);  // its side
    for (int r = 10; r < 25; ++r)
      for (int c = 21; c <= 34; ++c) raw(r, c) = std::numeric_limits<float>::quiet_NaN();
    return raw;
  };
  Frontend f;
  const HeightGrid unseen = camera(21);
  ASSERT_EQ(f.run(unseen, 0.0).size(), 1u);
  EXPECT_EQ(f.filtered(25, 20), 0.f);  // the corner the median took
  const Object& box = f.objects[0];    // both faces (and the floor cells beside them)
  EXPECT_NEAR(box.height, 0.13f, 0.005f);
  EXPECT_LE(box.min.x(), g.cellCentre(Index(25, 20)).x());
  EXPECT_GE(box.max.x(), g.cellCentre(Index(25, 34)).x());
  EXPECT_LE(box.min.y(), g.cellCentre(Index(11, 20)).y());
  EXPECT_GE(box.max.y(), g.cellCentre(Index(25, 20)).y());
  EXPECT_EQ(f.run(camera(23), 0.0).size(), 2u);  // faces that do not touch
  // The top filled with floor after the median (as ShadowFilling does): the raw heights
  // still say it was unseen.
  HeightGrid filled;
  f.median.filter(unseen, filled);
  for (int r = 10; r < 25; ++r)
    for (int c = 21; c <= 34; ++c) filled(r, c) = 0.f;
  f.normals.compute(filled, f.n);
  f.segmentation.segment(filled, f.n, f.seg);
  f.detection.detect(filled, f.seg, 0.0, f.objects);
  EXPECT_EQ(f.objects.size(), 2u);
  f.detection.detect(filled, f.seg, 0.0, f.objects, nullptr, &unseen);
  EXPECT_EQ(f.objects.size(), 1u);
  const HeightGrid other(GridGeometry(Position(0.f, 0.f), 0.02f, 40, 50), 0.f);
  EXPECT_THROW(f.detection.detect(filled, f.seg, 0.0, f.objects, nullptr, &other), Error);
  EXPECT_TRUE(f.objects.empty());
}

// Tracks a scenario from its true height grids at 30 fps and scores it: per frame every
// object with at least 20 cells in the grid is matched to the detection nearest its
// visible centroid (within 0.1 m); MOTA = 1 - (misses + false positives + identity
// switches) / ground-truth objects.
struct Score {
  int gt = 0, misses = 0, false_positives = 0, switches = 0;
  double mota() const { return 1.0 - double(misses + false_positives + switches) / gt; }
};

// fps and drop (the probability that a frame is lost, from a fixed seed) vary the rate.
Score trackScenario(const sim::Scenario& sc, double seconds, double fps = 30.0, double drop = 0.0) {
  const sim::Simulation sim(sc.scene);
  Frontend f;
  ObjectTracker tracker;
  Score s;
  std::map<std::uint32_t, int> last_id;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k <= static_cast<int>(seconds * fps); ++k) {
    const double t = k / fps;
    if (k > 0 && u(rng) < drop) continue;
    const sim::TopView truth = sim::renderTopView(sim.sceneAt(t), sc.grid);
    const auto& objects = f.run(truth.heights, t);
    tracker.update(objects, t);
    std::map<std::uint32_t, std::pair<Eigen::Vector2d, int>> visible;
    for (int r = 0; r < sc.grid.rows(); ++r)
      for (int c = 0; c < sc.grid.cols(); ++c)
        if (const std::uint32_t l = truth.labels(r, c)) {
          auto& v = visible[l];
          if (v.second == 0) v.first.setZero();
          v.first += sc.grid.cellCentre(Index(r, c)).cast<double>();
          ++v.second;
        }
    std::vector<char> matched(objects.size(), 0);
    for (auto& [label, v] : visible) {
      if (v.second < 20) continue;
      ++s.gt;
      const Eigen::Vector2f centre = (v.first / v.second).cast<float>();
      int best = -1;
      float dist = 0.1f;
      for (std::size_t i = 0; i < objects.size(); ++i)
        if ((objects[i].centroid.head<2>() - centre).norm() < dist)
          dist = (objects[i].centroid.head<2>() - centre).norm(), best = static_cast<int>(i);
      if (best < 0) {
        ++s.misses;
        continue;
      }
      matched[best] = 1;
      const int id = tracker.tracks()[tracker.objectTracks()[best]].id;
      if (last_id.count(label) && last_id[label] != id) ++s.switches;
      last_id[label] = id;
    }
    for (char m : matched) s.false_positives += !m;
  }
  return s;
}

// The crossing, fig5 and four random scenes (under the sanitizers: crossing and one random).
std::vector<sim::Scenario> trackingScenes() {
  if (predmap_test::kSanitized) return {sim::crossingScenario(), sim::randomScenario(1)};
  std::vector<sim::Scenario> scenes = {sim::crossingScenario(), sim::fig5Scenario()};
  for (std::uint32_t seed : {1u, 2u, 3u, 4u}) scenes.push_back(sim::randomScenario(seed));
  return scenes;
}

TEST(ObjectTracker, CrossingAndRandomScenesAgainstGroundTruth) {
  const std::vector<sim::Scenario> scenes = trackingScenes();
  for (const auto& sc : scenes) {
    const Score s = trackScenario(sc, 4.0);
    std::cout << sc.name << ": " << s.gt << " object-frames, " << s.misses << " misses, "
              << s.false_positives << " false positives, " << s.switches
              << " identity switches, MOTA " << s.mota() << "\n";
    EXPECT_GT(s.gt, 100) << sc.name;
    EXPECT_GE(s.mota(), 0.99) << sc.name;
    EXPECT_EQ(s.switches, 0) << sc.name;
  }
}

TEST(ObjectTracker, AppearDisappearAndStableIds) {
  ObjectTracker tracker;
  Object a, b;
  a.centroid = Eigen::Vector3f(1.f, 1.f, 0.1f);
  b.centroid = Eigen::Vector3f(3.f, 1.f, 0.1f);
  tracker.update({a}, 0.0);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const int id_a = tracker.tracks()[0].id;
  a.centroid.x() += 0.03f;
  tracker.update({b, a}, 0.1);  // b appears; a moved a little
  ASSERT_EQ(tracker.tracks().size(), 2u);
  EXPECT_EQ(tracker.tracks()[tracker.objectTracks()[1]].id, id_a);
  EXPECT_NE(tracker.tracks()[tracker.objectTracks()[0]].id, id_a);
  EXPECT_EQ(tracker.tracks()[tracker.objectTracks()[1]].history.size(), 2u);
  for (int k = 0; k < 6; ++k) tracker.update({b}, 0.2 + 0.1 * k);  // a left the view
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_NE(tracker.tracks()[0].id, id_a);
  tracker.update({a}, 1.0);  // comes back: a new id, never a reused one
  EXPECT_GT(tracker.tracks()[tracker.objectTracks()[0]].id, id_a + 1);
}

// Gating on predictions: the presets at half and a quarter of the frame rate, and at 30
// fps with 10% of the frames dropped at random (issue 16's bar: MOTA >= 0.99, no
// switches). At 7.5 fps the crossing boxes move more than the 0.21 m gate between frames
// before their tracks have a motion model; the gate of a track without one grows with the
// frame interval (gate_interval), which took 16 switches (MOTA 0.79) to none.
TEST(ObjectTracker, LowFrameRatesAndDroppedFrames) {
  const std::vector<sim::Scenario> scenes = trackingScenes();
  for (const auto& [fps, drop] :
       std::vector<std::pair<double, double>>{{15.0, 0.0}, {7.5, 0.0}, {30.0, 0.1}}) {
    for (const auto& sc : scenes) {
      const Score s = trackScenario(sc, 4.0, fps, drop);
      std::cout << sc.name << " at " << fps << " fps, " << 100 * drop << "% dropped: " << s.gt
                << " object-frames, " << s.misses << " misses, " << s.false_positives
                << " false positives, " << s.switches << " identity switches, MOTA " << s.mota()
                << "\n";
      EXPECT_GE(s.mota(), 0.99) << sc.name << " " << fps << " " << drop;
      EXPECT_EQ(s.switches, 0) << sc.name << " " << fps << " " << drop;
    }
  }
}

// A box sliding at 1.5 m/s seen at 15 fps (0.1 m per frame) and two frames dropped: it
// reappears 0.3 m from where it was last seen, beyond the 0.21 m gate of the last position,
// but within a centimetre of where its motion model puts it: the same track, no new id.
// Both association paths.
TEST(ObjectTracker, GatesOnThePredictedPositionAcrossDroppedFrames) {
  for (const long gating_min_pairs : {0L, std::numeric_limits<long>::max()}) {
    ObjectTracker::Parameters p;
    p.gating_min_pairs = gating_min_pairs;
    ObjectTracker tracker(p);
    Object box, still;
    still.centroid = Eigen::Vector3f(1.f, -1.f, 0.1f);
    for (int f = 0; f < 20; ++f) {
      if (f == 10 || f == 11) continue;  // dropped
      box.centroid = Eigen::Vector3f(0.5f + 0.1f * f, 0.3f, 0.1f);
      tracker.update({box, still}, f / 15.0);
    }
    ASSERT_EQ(tracker.tracks().size(), 2u) << gating_min_pairs;
    const Track& t = tracker.tracks()[static_cast<std::size_t>(tracker.objectTracks()[0])];
    EXPECT_EQ(t.id, 1) << "the box kept its first id";
    EXPECT_EQ(t.history.size(), 18u);
    EXPECT_TRUE(t.model.dynamic());
  }
}

// Hundreds of objects: the gated path (FLANN k-d tree, groups solved apart) associates
// exactly like the dense one.
TEST(ObjectTracker, GatedAssociationEqualsDense) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.f, 6.f), step(-0.04f, 0.04f);
  std::vector<Object> first(300);
  for (auto& o : first) o.centroid = Eigen::Vector3f(u(rng), u(rng), 0.1f);
  ObjectTracker::Parameters dense_params;
  dense_params.gating_min_pairs = std::numeric_limits<long>::max();
  ObjectTracker gated, dense(dense_params);
  gated.update(first, 0.0);
  dense.update(first, 0.0);
  for (int frame = 1; frame <= 5; ++frame) {
    std::vector<Object> next;
    for (std::size_t k = 0; k < first.size(); ++k) {
      if ((k + frame) % 17 == 0) continue;  // some disappear
      Object o = first[k];
      o.centroid += Eigen::Vector3f(step(rng), step(rng), 0.f);
      next.push_back(o);
    }
    for (int k = 0; k < 10; ++k) {  // and some appear
      Object o;
      o.centroid = Eigen::Vector3f(u(rng), u(rng), 0.1f);
      next.push_back(o);
    }
    gated.update(next, frame * 0.1);
    dense.update(next, frame * 0.1);
    ASSERT_EQ(gated.tracks().size(), dense.tracks().size());
    for (std::size_t i = 0; i < next.size(); ++i)
      ASSERT_EQ(gated.tracks()[gated.objectTracks()[i]].id,
                dense.tracks()[dense.objectTracks()[i]].id)
          << frame << " " << i;
    first = next;
  }
}

// Twelve seconds of a slow box at 30 fps: the history holds the last full_rate_samples samples at
// the full rate and one per history_spacing before them, back to history_seconds, so its size is
// bounded; its motion class follows its height and the shape of its top.
TEST(ObjectTracker, HistoriesSpanTheTrackThinnedOutAndClassified) {
  ObjectTracker::Parameters p;
  ObjectTracker tracker(p);
  Object box, person;
  box.height = 0.3f, box.top_share = 0.8f;
  person.height = 1.7f, person.top_share = 0.1f;
  for (int f = 0; f <= 360; ++f) {
    box.centroid = Eigen::Vector3f(0.5f + 0.01f * f / 30.f, 0.3f, 0.15f);
    person.centroid = Eigen::Vector3f(1.f, -1.f + 0.8f * f / 30.f, 0.9f);
    box.top_centre = box.centroid.head<2>(), person.top_centre = person.centroid.head<2>();
    tracker.update({box, person}, f / 30.0);
  }
  const Track& t = tracker.tracks()[static_cast<std::size_t>(tracker.objectTracks()[0])];
  const TrackHistory& h = t.history;
  ASSERT_GE(h.size(), static_cast<std::size_t>(p.full_rate_samples));
  EXPECT_LE(h.size(), static_cast<std::size_t>(p.full_rate_samples +
                                               p.history_seconds / p.history_spacing + 2));
  EXPECT_LE(h.back().stamp - h.front().stamp, p.history_seconds + 1e-9);
  EXPECT_GE(h.back().stamp - h.front().stamp, p.history_seconds - p.history_spacing - 1e-9);
  for (std::size_t k = 1; k < h.size(); ++k) {
    if (k + p.full_rate_samples >= h.size())
      EXPECT_NEAR(h[k].stamp - h[k - 1].stamp, 1.0 / 30.0, 1e-9) << k;
    else
      EXPECT_GE(h[k].stamp - h[k - 1].stamp, p.history_spacing - 1e-9) << k;
  }
  EXPECT_EQ(t.motion_class, MotionClass::Sliding);
  EXPECT_EQ(t.detections, 361);
  EXPECT_EQ(tracker.tracks()[static_cast<std::size_t>(tracker.objectTracks()[1])].motion_class,
            MotionClass::Free);
  // A round object is a rolling one.
  ObjectTracker round;
  box.top_share = 0.3f;
  round.update({box}, 0.0);
  EXPECT_EQ(round.tracks()[0].motion_class, MotionClass::Rolling);
  p.history_spacing = 0.0;
  EXPECT_THROW(ObjectTracker bad(p), Error);
  p.history_spacing = 0.1, p.history_seconds = NAN;
  EXPECT_THROW(ObjectTracker bad(p), Error);
  p.history_seconds = 10.0, p.flat_top_share = 1.5f;
  EXPECT_THROW(ObjectTracker bad(p), Error);
}

// Issue 16 item 2: a track's view bias is the RMS distance between its top's centre and its
// centroid (a ball seen from one side: its centroid leans toward the camera), and its
// motion model's uncertainty carries it, scaled by view_bias_scale; an object seen whole
// (both centres agree) or without a top adds nothing.
TEST(ObjectTracker, TheViewBiasWidensTheUncertainty) {
  ObjectTracker tracker;
  Object ball, whole, topless;
  ball.height = 0.2f, ball.top_share = 0.3f;
  whole.height = 0.2f, whole.top_share = 0.8f;
  topless.height = 0.2f, topless.top_share = 0.f;
  for (int f = 0; f < 40; ++f) {
    const float x = 1.f + 0.5f * f / 30.f;
    ball.centroid = Eigen::Vector3f(x, 0.f, 0.1f);
    ball.top_centre = Position(x + (f % 2 ? 0.02f : 0.04f), 0.f);  // RMS 3.16 cm apart
    whole.centroid = Eigen::Vector3f(x, 1.f, 0.1f), whole.top_centre = Position(x, 1.f);
    topless.centroid = Eigen::Vector3f(x, -1.f, 0.1f),
    topless.top_centre = Position(x + 0.3f, -1.f);
    tracker.update({ball, whole, topless}, f / 30.0);
  }
  const auto track = [&](int i) {
    return tracker.tracks()[static_cast<std::size_t>(tracker.objectTracks()[i])];
  };
  EXPECT_NEAR(track(0).view_bias, std::sqrt(0.5f * (0.02f * 0.02f + 0.04f * 0.04f)), 2e-3f);
  const double scale = ObjectTracker::Parameters().view_bias_scale;
  EXPECT_NEAR(track(0).model.view_sigma, scale * track(0).view_bias, 1e-6);
  EXPECT_EQ(track(1).view_bias, 0.f);
  EXPECT_EQ(track(2).view_bias, 0.f);
  const double t = track(0).model.t_ref;
  EXPECT_GE(track(0).model.uncertainty(t), 2.0 * scale * track(0).view_bias - 1e-6);
  EXPECT_LT(track(1).model.uncertainty(t), track(0).model.uncertainty(t));
  ObjectTracker::Parameters p;
  p.view_bias_scale = -1.f;
  EXPECT_THROW(ObjectTracker bad(p), Error);
  p.view_bias_scale = NAN;
  EXPECT_THROW(ObjectTracker bad(p), Error);
}

// An object entering the image at its side: while it is cut by the border its centroid lags
// its centre and catches up as more of it comes into view (here 1 cm a frame), so it moves
// faster than the object (a rolling ball fitted as speeding up). Once
// the track has whole_samples samples seen whole, its fit leaves the partly seen ones out;
// until then it fits them all (the only data there is), and those of an object leaving the
// view stay in.
TEST(ObjectTracker, PartlySeenSamplesLeaveTheFitOnceTheObjectIsSeenWhole) {
  ObjectTracker tracker;
  const int whole_samples = ObjectTracker::Parameters().whole_samples;
  Object o;
  o.height = 0.2f;
  const float speed = 0.5f;  // m/s along +y
  const int partial_frames = 12;
  for (int f = 0; f < partial_frames + 15; ++f) {
    const double t = f / 30.0;
    float y = -1.f + speed * static_cast<float>(t);
    o.at_view_edge = f < partial_frames;
    if (o.at_view_edge) y -= 0.01f * static_cast<float>(partial_frames - f);  // behind, catching up
    o.centroid = Eigen::Vector3f(2.f, y, 0.1f);
    tracker.update({o}, t);
    const Track& track = tracker.tracks().at(0);
    const int whole = std::max(0, f + 1 - partial_frames);
    ASSERT_EQ(track.history.size(), static_cast<std::size_t>(f + 1));
    EXPECT_EQ(track.history.back().partial, o.at_view_edge);
    if (whole >= whole_samples) {
      EXPECT_LE(track.model.frames, whole) << "frame " << f;
      EXPECT_NEAR(track.model.velocity(t).y(), speed, 0.02f) << "frame " << f;
    } else if (f >= 3) {
      EXPECT_EQ(track.model.frames, f + 1) << "frame " << f;  // every sample, partial or not
    }
  }
  // Leaving the view: the partly seen samples after the whole ones stay in the fit (the
  // model follows the detections that association compares it with).
  for (int f = partial_frames + 15; f < partial_frames + 20; ++f) {
    const double t = f / 30.0;
    o.at_view_edge = true;
    o.centroid = Eigen::Vector3f(2.f, -1.f + speed * static_cast<float>(t) - 0.005f, 0.1f);
    tracker.update({o}, t);
    ASSERT_EQ(tracker.tracks().size(), 1u);
    EXPECT_EQ(tracker.tracks()[0].model.t_ref, t) << "the latest sample is fitted";
  }
  // Without the flag the same positions give a track that runs fast.
  ObjectTracker blind;
  for (int f = 0; f < partial_frames + whole_samples; ++f) {
    const double t = f / 30.0;
    float y = -1.f + speed * static_cast<float>(t);
    if (f < partial_frames) y -= 0.01f * static_cast<float>(partial_frames - f);
    o.at_view_edge = false;
    o.centroid = Eigen::Vector3f(2.f, y, 0.1f);
    blind.update({o}, t);
  }
  const double t_end = (partial_frames + whole_samples - 1) / 30.0;
  EXPECT_GT(std::abs(blind.tracks().at(0).model.velocity(t_end).y() - speed), 0.05f);
  // A few whole samples at the end of a slide that look static do not stop a track whose
  // partly seen samples moved: the fit to all of them decides (a static track's cells
  // would go into the global map while it still slides).
  ObjectTracker sliding;
  for (int f = 0; f < 20 + whole_samples; ++f) {
    const double t = f / 30.0;
    o.at_view_edge = f < 20;
    o.centroid =
        Eigen::Vector3f(2.f, -1.f + speed * static_cast<float>(std::min(f, 20)) / 30.f, 0.1f);
    sliding.update({o}, t);
  }
  EXPECT_TRUE(sliding.tracks().at(0).model.dynamic());
  ObjectTracker::Parameters p;
  p.whole_samples = 0;
  EXPECT_THROW(ObjectTracker bad(p), Error);
}

// A head turning past a standing box: while the border cuts it, its centroid moves with the
// border (here 8 cm a second toward the cut, +x), but its far faces, those facing away from
// the cut (Object::far_reach, directions within 40 degrees of -x), stand still. Such
// partial samples are placed where the box stands, so the track stays static, also once the
// box is seen whole. A box whose far faces move, away from the cut or along the border, is
// moving; so is a drifting centroid under a camera that stands still.
TEST(ObjectTracker, PartlySeenSamplesWhoseFarFacesStandStillAreStatic) {
  // Directions 7, 8 and 9 of 16 (157.5, 180 and 202.5 degrees) face away from a cut at +x.
  const auto partial = [](const Eigen::Vector2f& centre, const Eigen::Vector2f& drift) {
    Object o;
    o.height = 0.2f;
    o.at_view_edge = true;
    o.view_moved = true;  // the head turns
    o.centroid = Eigen::Vector3f(centre.x() + drift.x(), centre.y() + drift.y(), 0.1f);
    for (int k : {7, 8, 9}) {
      const float a = 2.f * static_cast<float>(M_PI) * k / Object::kReachDirections;
      const Eigen::Vector2f d(std::cos(a), std::sin(a));
      o.far_reach[static_cast<std::size_t>(k)] = d.dot(centre) + 0.15f;  // a 0.3 m box's faces
    }
    return o;
  };
  const Eigen::Vector2f at(2.f, 0.5f);
  ObjectTracker standing;
  for (int f = 0; f < 45; ++f) {  // 1.5 s seen in part, then 0.5 s whole
    const double t = f / 30.0;
    // The centroid lags the centre by 12 cm at first and catches up while the view opens.
    const Eigen::Vector2f drift(f < 30 ? 0.08f * static_cast<float>(t) - 0.12f : 0.f, 0.f);
    Object o = partial(at, drift);
    if (f >= 30) o.at_view_edge = false, o.far_reach = Object::nanReach();
    standing.update({o}, t);
    ASSERT_EQ(standing.tracks().size(), 1u);
    EXPECT_FALSE(standing.tracks()[0].model.dynamic()) << "frame " << f;
  }
  EXPECT_LT((standing.tracks()[0].model.predict(3.0) - at).norm(), 0.01f);
  // Without far reaches, or with a camera that stands still (whose border reveals nothing),
  // the same drift reads as motion.
  for (const bool reaches : {false, true}) {
    ObjectTracker blind;
    bool moved = false;
    for (int f = 0; f < 30; ++f) {
      Object o = partial(at, Eigen::Vector2f(0.08f * static_cast<float>(f) / 30.f, 0.f));
      if (!reaches) o.far_reach = Object::nanReach();
      o.view_moved = !reaches;
      blind.update({o}, f / 30.0);
      moved = moved || blind.tracks()[0].model.dynamic();
    }
    EXPECT_TRUE(moved) << (reaches ? "a still camera" : "no far reaches");
  }
  // Moving at 0.15 m/s away from the cut, or at 0.3 m/s along the border (which the far
  // faces show at sin 22.5 degrees of it): dynamic within the second.
  for (const Eigen::Vector2f& v : {Eigen::Vector2f(-0.15f, 0.f), Eigen::Vector2f(0.f, 0.3f)}) {
    ObjectTracker moving;
    for (int f = 0; f < 30; ++f) {
      const Eigen::Vector2f centre = at + v * static_cast<float>(f / 30.0);
      moving.update({partial(centre, Eigen::Vector2f::Zero())}, f / 30.0);
    }
    EXPECT_TRUE(moving.tracks().at(0).model.dynamic()) << v.transpose();
    EXPECT_NEAR(moving.tracks()[0].model.velocity(29 / 30.0).dot(v.normalized()), v.norm(), 0.03f)
        << v.transpose();
  }
}

// The tracked point: a flat top seen well is followed by its centre (the head camera sees a
// box's top whole, while the centroid of its seen cells leans toward the camera); a dome,
// a top of a few grazing cells, or an object made by hand by its centroid.
TEST(ObjectDetection, TrackedPointIsTheCentreOfAFlatTop) {
  Object o;
  o.centroid = Eigen::Vector3f(2.f, 0.5f, 0.1f);
  o.top_centre = Position(2.1f, 0.5f);
  EXPECT_EQ(o.trackedPoint(0.55f), Eigen::Vector2f(2.f, 0.5f));  // not described: the centroid
  o.top_share = 0.8f;
  EXPECT_EQ(o.trackedPoint(0.55f), Eigen::Vector2f(2.1f, 0.5f));
  o.top_share = 0.3f;
  EXPECT_EQ(o.trackedPoint(0.55f), Eigen::Vector2f(2.f, 0.5f));
  // describeTop on a 10 x 10 cell box top with one noise spike: the spike does not become
  // the top, and the top's centre stays the box's.
  const GridGeometry g(Position(0.f, 0.f), 0.02f, 50, 50);
  Object box;
  box.cell = Index(20, 20);
  for (int r = -5; r < 5; ++r)
    for (int c = -5; c < 5; ++c) box.cells.push_back({r, c, 0.2f});
  for (int c = -6; c <= 5; ++c) box.cells.push_back({-6, c, 0.05f});  // a low rim row
  box.cells.push_back({4, 4, 0.45f});                                 // a spike
  describeTop(g, 0.03f, box);
  EXPECT_NEAR(box.top_share, 101.f / box.cells.size(), 1e-6f);
  const Position centre = g.cellCentre(Index(20, 20)) - Position(0.01f, 0.01f);
  EXPECT_LT((box.top_centre - centre).norm(), 0.002f);
  ObjectDetection::Parameters p;
  p.flat_top_tolerance = -1.f;
  EXPECT_THROW(ObjectDetection bad(p), Error);
}

TEST(ObjectTracker, ObjectsWithoutCellsAndSingleFrameTracks) {
  ObjectTracker tracker;
  Object empty;  // no cells: tracked by its centroid like any other
  empty.centroid = Eigen::Vector3f(2.f, 0.f, 0.f);
  tracker.update({empty}, 0.0);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track& t = tracker.tracks()[0];
  EXPECT_EQ(t.history.size(), 1u);
  EXPECT_EQ(t.model.kind, MotionModel::Kind::None);  // a single frame: no prediction
  EXPECT_FALSE(t.model.dynamic());
  EXPECT_TRUE(t.model.predict(5.0).allFinite());
}

TEST(ObjectTracker, BadGateIntervalIsAnError) {
  ObjectTracker::Parameters p;
  p.gate_interval = 0.0;
  EXPECT_THROW(ObjectTracker bad(p), Error);
  p.gate_interval = NAN;
  EXPECT_THROW(ObjectTracker bad(p), Error);
}

TEST(ObjectTracker, StampsThatGoBackwardsAreRejected) {
  ObjectTracker tracker;
  tracker.update({}, 1.0);
  try {
    tracker.update({}, 1.0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame rejected"), std::string::npos);
  }
  EXPECT_THROW(tracker.update({}, 0.5), Error);
  EXPECT_THROW(tracker.update({}, NAN), Error);
  EXPECT_NO_THROW(tracker.update({}, 1.5));
  ObjectTracker::Parameters p;
  p.min_score = 2.0;
  EXPECT_THROW(ObjectTracker bad(p), Error);
}

}  // namespace
