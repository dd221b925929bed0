// PredictionMapBuilder and PredictionMapSet against the simulator's ground truth: the
// predicted footprints at t0 + k dt, static cells across the maps, uncovered cells, and the
// query API's rounding, clamping and interval answers.
#include <predmap/common/error.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/planning/foothold.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>

#include <iomanip>
#include <iostream>
#include <random>

using namespace predmap;

namespace {

bool moving(const sim::Scene& scene, std::uint32_t label) {
  return label > 0 && scene.objects[label - 1].motion.type != sim::Motion::Type::Static;
}

// Runs the pipeline on the scenario's true top views at 30 fps for `seconds`; returns the
// last snapshot.
PredictionMapSet::ConstPtr runSequence(const sim::Scenario& sc, double seconds,
                                       Pipeline& pipeline) {
  const sim::Simulation sim(sc.scene);
  PredictionMapSet::ConstPtr set;
  for (int f = 0; f / 30.0 <= seconds + 1e-9; ++f)
    set = pipeline.update(sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights, f / 30.0);
  return set;
}

PipelineConfig paperConfig(const sim::Scenario& sc) {
  PipelineConfig c;
  c.grid = sc.grid;
  c.prediction.uncertainty_scale = 0.f;  // the paper's footprints, for the IoU
  return c;
}

// IoU of the predicted dynamic cells of map k and the true moving objects' cells.
double footprintIoU(const PredictionMapSet& set, const sim::Scenario& sc,
                    const sim::Simulation& sim, int k) {
  LabelGrid labels;
  set.materialize(k, nullptr, nullptr, nullptr, &labels);
  const sim::TopView truth = sim::renderTopView(sim.sceneAt(set.mapTime(k)), sc.grid);
  std::size_t inter = 0, uni = 0;
  for (int r = 0; r < sc.grid.rows(); ++r)
    for (int c = 0; c < sc.grid.cols(); ++c) {
      const bool p = labels(r, c) == PredictionMapSet::kDynamicLabel;
      const bool t = moving(sc.scene, truth.labels(r, c));
      inter += p && t;
      uni += p || t;
    }
  return uni ? static_cast<double>(inter) / uni : 1.0;
}

}  // namespace

TEST(PredictionMaps, Fig5FootprintsAgreeWithTheTrueSceneOverTheHorizon) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  Pipeline pipeline(paperConfig(sc));
  // At 0.3 s all three still move (the sliding boxes stop at 0.41 s and 0.52 s).
  const auto set = runSequence(sc, 0.3, pipeline);
  ASSERT_EQ(set->mapCount(), 21);
  ASSERT_EQ(set->objects().size(), 3u);  // the three moving objects, none of the static ones
  std::cout << "fig5 footprint IoU by horizon:";
  for (int k = 0; k <= 8; ++k) {
    const double iou = footprintIoU(*set, sc, sim, k);
    std::cout << " " << k * 0.5 << "s=" << std::fixed << std::setprecision(3) << iou;
    if (k <= 4) {
      EXPECT_GE(iou, 0.8) << "at " << k * 0.5 << " s";
    }
  }
  std::cout << "\n";
}

TEST(PredictionMaps, OncomingBallPredictedAlongItsPath) {
  const sim::Scenario sc = sim::oncomingScenario();
  const sim::Simulation sim(sc.scene);
  Pipeline pipeline(paperConfig(sc));
  const auto set = runSequence(sc, 1.0, pipeline);
  ASSERT_EQ(set->objects().size(), 1u);
  std::cout << "oncoming footprint IoU by horizon:";
  for (int k = 0; k <= 8; ++k) {
    const double iou = footprintIoU(*set, sc, sim, k);
    std::cout << " " << k * 0.5 << "s=" << std::fixed << std::setprecision(3) << iou;
    if (k <= 1) {
      EXPECT_GE(iou, 0.8) << "at " << k * 0.5 << " s";
    }
  }
  std::cout << "\n";
  // The predicted centroid follows the true one. The ball decelerates slightly (rolling
  // resistance, 0.02 m/s^2): over one second of a 2 cm grid the centroids' steps swamp
  // that (their own quadratic term points the other way), and the rolling prior (0.06 +-
  // 0.06 m/s^2) only tempers it, so the prediction runs ahead by ~3.5 cm/s.
  const auto& o = set->objects()[0];
  for (int k = 0; k <= 4; ++k) {
    const Eigen::Vector2f truth = sim.state(1, set->mapTime(k)).position.head<2>();
    EXPECT_LT((set->placement(o, k).position - truth).norm(), 0.08f) << k;
  }
}

TEST(PredictionMaps, StaticCellsAreIdenticalAcrossTheMaps) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(paperConfig(sc));
  const auto set = runSequence(sc, 0.5, pipeline);
  HeightGrid h0, hk;
  ClassGrid c0, ck;
  set->materialize(0, &h0, &c0, nullptr);
  const HeightGrid& measured = pipeline.heights();
  std::size_t static_cells = 0;
  for (int k = 1; k < set->mapCount(); ++k) {
    set->materialize(k, &hk, &ck, nullptr);
    for (int r = 0; r < sc.grid.rows(); ++r)
      for (int c = 0; c < sc.grid.cols(); ++c) {
        if (set->occupancy(Index(r, c)) != 0) continue;  // some map has a moving object here
        ASSERT_EQ(ck(r, c), c0(r, c)) << r << "," << c << " map " << k;
        ASSERT_TRUE(hk(r, c) == h0(r, c) || (std::isnan(hk(r, c)) && std::isnan(h0(r, c))));
        // ... and equal to the measured grid wherever no moving object was removed.
        if (set->baseLabels()(r, c) == pipeline.segmentation().labels(r, c) &&
            std::isfinite(measured(r, c))) {
          ASSERT_EQ(hk(r, c), measured(r, c));
        }
        static_cells += k == 1;
      }
  }
  EXPECT_GT(static_cells, 30000u);
  // The static objects (the flat box, the tall box, the cylinder) are in every map.
  for (int k = 0; k < set->mapCount(); ++k)
    for (int i = 0; i < 3; ++i)
      EXPECT_GT(set->height(sc.scene.objects[i].position.head<2>(), set->mapTime(k)), 0.09f) << i;
}

TEST(PredictionMaps, ADynamicObjectsOldPositionIsFreeInFutureMaps) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  Pipeline pipeline(paperConfig(sc));
  const auto set = runSequence(sc, 0.5, pipeline);
  // The ball (object 5, 0.24 m wide) rolls at 0.5 m/s: from 1 s on it is clear of where it was.
  const Eigen::Vector2f at_t0 = sim.state(5, set->stamp()).position.head<2>();
  EXPECT_EQ(set->at(at_t0, set->stamp()).label, PredictionMapSet::kDynamicLabel);
  for (int k = 2; k < set->mapCount(); ++k) {
    const auto s = set->at(at_t0, set->mapTime(k));
    EXPECT_FALSE(s.dynamic) << k;
    EXPECT_EQ(s.cls, CellClass::Planar) << k;  // the floor, filled from the support plane
    EXPECT_NEAR(s.height, 0.f, 0.01f) << k;
  }
  double first = 0, last = 0;
  ASSERT_TRUE(set->occupiedInterval(at_t0, first, last));
  EXPECT_DOUBLE_EQ(first, set->stamp());
  EXPECT_LE(last, set->stamp() + 0.5);
  EXPECT_FALSE(set->isFree(at_t0, set->stamp(), set->stamp() + 0.2));
  EXPECT_TRUE(set->isFree(at_t0, set->stamp() + 1.0, set->stamp() + 30.0));
}

TEST(PredictionMaps, UncertaintyGrowsTheFootprints) {
  const sim::Scenario sc = sim::fig5Scenario();
  PipelineConfig c = paperConfig(sc);
  Pipeline paper(c);
  c.prediction.uncertainty_scale = 1.f;
  Pipeline grown(c);
  const auto a = runSequence(sc, 0.5, paper);
  const auto b = runSequence(sc, 0.5, grown);
  const auto count = [&](const PredictionMapSet& s, int k) {
    LabelGrid l;
    s.materialize(k, nullptr, nullptr, nullptr, &l);
    return (l.data() == PredictionMapSet::kDynamicLabel).count();
  };
  long grown_cells = 0, paper_cells = 0;
  for (int k = 0; k < a->mapCount(); ++k) paper_cells += count(*a, k), grown_cells += count(*b, k);
  EXPECT_GT(grown_cells, paper_cells);  // noise-free tracks: small, growing uncertainty
  for (const auto& o : b->objects()) {
    EXPECT_LE(b->placement(o, 20).growth, c.prediction.max_growth);
    EXPECT_GE(b->placement(o, 20).growth, b->placement(o, 1).growth);
  }
}

// A passive object's early-stop hypothesis: a second entry for the same track, with the
// same template and growths, placed as if it decelerated early_stop_sigmas standard errors
// harder: it stops sooner, never further along the path than the nominal entry. fig5's ball
// after 0.3 s (its deceleration is mostly the rolling prior's guess) gets one; with the
// hypothesis off, every track has one entry. Free objects never get one.
TEST(PredictionMaps, PassiveObjectsAreAlsoPlacedWhereTheyWouldStopSooner) {
  const sim::Scenario sc = sim::fig5Scenario();
  PipelineConfig c;
  c.grid = sc.grid;
  c.prediction.early_stop_sigmas = 2.f;  // the default, set for the comparison below
  Pipeline pipeline(c);
  const auto set = runSequence(sc, 0.3, pipeline);
  const auto& objects = set->objects();
  int hedged = 0;
  for (std::size_t i = 1; i < objects.size(); ++i) {
    if (objects[i].track_id != objects[i - 1].track_id) continue;
    ++hedged;
    const PredictionMapSet::PredictedObject& nominal = objects[i - 1];
    const PredictionMapSet::PredictedObject& early = objects[i];
    ASSERT_NE(nominal.model.physics, MotionModel::Physics::None);
    EXPECT_EQ(early.window_offset, nominal.window_offset);  // one template
    EXPECT_LT(early.model.stop_tau, nominal.model.stop_tau);
    EXPECT_LT(early.model.half_acceleration, std::min(nominal.model.half_acceleration, 0.0));
    const Eigen::Vector2f from = set->placement(nominal, 0).position;
    const Eigen::Vector2f along = nominal.model.direction;
    float apart = 0.f;
    for (int k = 0; k < set->mapCount(); ++k) {
      const auto& a = set->placement(nominal, k);
      const auto& b = set->placement(early, k);
      EXPECT_EQ(a.growth, b.growth) << k;
      EXPECT_LE((b.position - from).dot(along), (a.position - from).dot(along) + 1e-4f) << k;
      apart = std::max(apart, (a.position - b.position).norm() - a.growth);
    }
    EXPECT_GT(apart, 0.f) << "kept only where it leaves the nominal growth";
    if (i + 1 < objects.size()) {
      EXPECT_NE(objects[i + 1].track_id, early.track_id);
    }
  }
  EXPECT_GE(hedged, 1);
  c.prediction.early_stop_sigmas = 0.f;
  Pipeline off(c);
  const auto plain = runSequence(sc, 0.3, off);
  for (std::size_t i = 1; i < plain->objects().size(); ++i)
    EXPECT_NE(plain->objects()[i].track_id, plain->objects()[i - 1].track_id);
  EXPECT_EQ(plain->objects().size() + static_cast<std::size_t>(hedged), objects.size());
  PredictionMapBuilder::Parameters bad;
  bad.early_stop_sigmas = -1.f;
  EXPECT_THROW(PredictionMapBuilder b(bad), Error);
  bad.early_stop_sigmas = NAN;
  EXPECT_THROW(PredictionMapBuilder b(bad), Error);
}

// The occupancy bits (one pass per run of maps with the same placement, none where an
// early-stop entry's placement is its nominal one's) are exactly the maps' dynamic cells.
TEST(PredictionMaps, TheOccupancyBitsAreTheMapsDynamicCells) {
  const sim::Scenario sc = sim::fig5Scenario();
  for (const float early_stop : {0.f, 2.f}) {
    PipelineConfig c;
    c.grid = sc.grid;
    c.prediction.early_stop_sigmas = early_stop;
    Pipeline pipeline(c);
    const auto set = runSequence(sc, 0.3, pipeline);
    ASSERT_GE(set->objects().size(), 3u);
    const GridGeometry& g = set->geometry();
    int covered = 0;
    for (int r = 0; r < g.rows(); ++r)
      for (int col = 0; col < g.cols(); ++col) {
        const Index i(r, col);
        for (int k = 0; k < set->mapCount(); ++k) {
          const bool bit = (set->occupancy(i) >> k) & 1u;
          ASSERT_EQ(bit, set->cell(i, k).dynamic) << r << " " << col << " map " << k;
          covered += bit;
        }
      }
    EXPECT_GT(covered, 1000) << early_stop;
  }
}

TEST(PredictionMapSet, MapIndexRoundsToTheNearestAndClamps) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(paperConfig(sc));
  const auto set = runSequence(sc, 0.2, pipeline);
  const double t0 = set->stamp();
  EXPECT_EQ(set->mapIndex(t0).index, 0);
  EXPECT_EQ(set->mapIndex(t0 + 0.24).index, 0);
  EXPECT_EQ(set->mapIndex(t0 + 0.25).index, 1);  // ties round up
  EXPECT_EQ(set->mapIndex(t0 + 0.74).index, 1);
  const auto before = set->mapIndex(t0 - 3.0);
  EXPECT_EQ(before.index, 0);
  EXPECT_TRUE(before.before_start);
  const auto end = set->mapIndex(t0 + 10.0);
  EXPECT_EQ(end.index, 20);
  EXPECT_FALSE(end.beyond_horizon);
  const auto past = set->mapIndex(t0 + 10.3);
  EXPECT_EQ(past.index, 20);
  EXPECT_TRUE(past.beyond_horizon);
  EXPECT_TRUE(set->mapIndex(NAN).before_start);
  EXPECT_THROW(set->isFree(Position(2.f, 0.f), t0 + 2.0, t0 + 1.0), Error);
  EXPECT_THROW(set->materialize(21, nullptr, nullptr, nullptr), Error);
  // Outside the grid: unknown and free.
  EXPECT_EQ(set->cellClass(Position(-5.f, 0.f), t0), CellClass::Unknown);
  EXPECT_TRUE(set->isFree(Position(-5.f, 0.f), t0, t0 + 10.0));
}

TEST(PredictionMapSet, FootholdChecks) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(paperConfig(sc));
  const auto set = runSequence(sc, 0.3, pipeline);
  const double t0 = set->stamp();
  using Reason = FootholdResult::Reason;
  Sole foot;
  foot.centre = Position(1.0f, 0.0f);  // open floor
  auto r = checkFoothold(*set, foot, t0, 0.02f);
  EXPECT_TRUE(r.ok());
  EXPECT_NEAR(r.height, 0.f, 0.005f);
  foot.centre = sc.scene.objects[0].position.head<2>();  // on the flat box (0.5 x 0.4, yaw 0.3)
  foot.yaw = 0.3f;
  r = checkFoothold(*set, foot, t0, 0.02f);
  EXPECT_TRUE(r.ok()) << static_cast<int>(r.reason);
  EXPECT_NEAR(r.height, 0.1f, 0.01f);
  foot.centre +=
      Eigen::Vector2f(0.2f * std::cos(0.3f), 0.2f * std::sin(0.3f));  // half off its edge
  r = checkFoothold(*set, foot, t0, 0.02f);
  EXPECT_TRUE(r.reason == Reason::NotPlanar || r.reason == Reason::MixedSegments)
      << static_cast<int>(r.reason);
  foot.centre = Position(1.0f, 0.0f);
  foot.yaw = 0.f;
  EXPECT_TRUE(isFoothold(*set, foot, t0, set->inflationRadius()));
  EXPECT_THROW(checkFoothold(*set, foot, t0, set->inflationRadius() + 0.01f),
               Error);  // never passes
  EXPECT_THROW(checkFoothold(*set, foot, t0, -0.01f), Error);
  foot.centre =
      sc.scene.objects[2].position.head<2>() + Eigen::Vector2f(0.3f, 0.f);  // beside the cylinder
  EXPECT_EQ(checkFoothold(*set, foot, t0, 0.14f).reason, Reason::NearEdge);
  foot.centre = sc.scene.objects[5].position.head<2>();  // the ball
  EXPECT_EQ(checkFoothold(*set, foot, 0.0, 0.02f).reason, Reason::Dynamic);
  foot.centre = Position(4.45f, 1.95f);
  EXPECT_EQ(checkFoothold(*set, foot, t0, 0.02f).reason, Reason::OutsideMap);
}

// The foothold test reads the base map directly where no placement's window reaches
// (placementsTouch): over random soles, near and far from the moving objects, in every
// map, it agrees with a brute force over cell(i, k).
TEST(PredictionMapSet, FootholdFastPathAgreesWithTheCellQueries) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(paperConfig(sc));
  const auto set = runSequence(sc, 0.5, pipeline);
  ASSERT_FALSE(set->objects().empty());
  const GridGeometry& g = set->geometry();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x(g.origin().x(), g.origin().x() + g.length().x());
  std::uniform_real_distribution<float> y(g.origin().y(), g.origin().y() + g.length().y());
  std::uniform_real_distribution<float> yaw(-3.2f, 3.2f);
  int touching = 0, ok = 0;
  for (int n = 0; n < 3000; ++n) {
    const int k = n % set->mapCount();
    const double t = set->mapTime(k);
    Sole sole(Position(x(rng), y(rng)), yaw(rng));
    if (n % 2 == 0) {  // half of them near an object's placement
      const auto& o = set->objects()[static_cast<std::size_t>(n / 2) % set->objects().size()];
      sole.centre = set->placement(o, k).position +
                    Position(x(rng), y(rng)).cwiseProduct(Position(0.1f, 0.1f));
    }
    const FootholdResult r = checkFoothold(*set, sole, t, 0.02f);
    if (r.reason == FootholdResult::Reason::OutsideMap) continue;
    // The same cells (forEachCellIn is tested against a brute force in test_oriented_rectangle),
    // each through cell(i, k).
    FootholdResult::Reason worst = FootholdResult::Reason::Ok;
    std::uint32_t label = 0;
    bool first = true;
    double sum = 0.0;
    int count = 0;
    forEachCellIn(g, sole, [&](const Index& i) {
      const auto s = set->cell(i, k);
      using R = FootholdResult::Reason;
      R why = R::Ok;
      if (s.cls == CellClass::Unknown)
        why = R::Unknown;
      else if (s.dynamic)
        why = R::Dynamic;
      else if (s.cls != CellClass::Planar)
        why = R::NotPlanar;
      else if (!first && s.label != label)
        why = R::MixedSegments;
      else if (s.edge_distance < 0.02f)
        why = R::NearEdge;
      if (first && s.cls == CellClass::Planar) label = s.label, first = false;
      if (why != R::Ok && (worst == R::Ok || why < worst)) worst = why;
      sum += s.height;
      ++count;
    });
    ASSERT_GT(count, 0);
    Index centre;
    g.index(sole.centre, centre);
    touching += set->placementsTouch(centre, centre, k);
    ASSERT_EQ(r.reason, worst) << n;
    if (!r.ok()) continue;
    ++ok;
    EXPECT_FLOAT_EQ(r.height, static_cast<float>(sum / count)) << n;
  }
  EXPECT_GT(ok, 100);
  EXPECT_GT(touching, 0);
}

// A set is made from a Data whose parts it checks against each other; release() hands the
// storage back for refilling and assign() takes it again, answering as before.
TEST(PredictionMapSet, DataThatDisagreesIsAnError) {
  const sim::Scenario sc = sim::fig5Scenario();
  Pipeline pipeline(paperConfig(sc));
  const auto built = runSequence(sc, 0.5, pipeline);
  ASSERT_FALSE(built->objects().empty());
  PredictionMapSet set = *built;
  const PredictionMapSet::Data good = set.release();
  EXPECT_EQ(set.mapCount(), 0);  // empty after release
  set.assign(good);
  EXPECT_EQ(set.mapCount(), built->mapCount());
  const Position ball = built->objects()[0].centroid.head<2>();
  for (int k = 0; k < set.mapCount(); ++k)
    EXPECT_EQ(set.at(ball, set.mapTime(k)).dynamic, built->at(ball, built->mapTime(k)).dynamic);
  const auto rejects = [&](const char* what, auto&& damage) {
    PredictionMapSet::Data d = good;
    damage(d);
    PredictionMapSet s;
    EXPECT_THROW(s.assign(std::move(d)), Error) << what;
    EXPECT_EQ(s.mapCount(), 0) << what;
    d = good;
    damage(d);
    EXPECT_THROW(PredictionMapSet from(std::move(d)), Error) << what;
  };
  rejects("t0", [](auto& d) { d.t0 = NAN; });
  rejects("dt", [](auto& d) { d.dt = 0.0; });
  rejects("maps", [](auto& d) { d.maps = 65; });
  rejects("no maps", [](auto& d) { d.maps = 0; });
  rejects("inflation", [](auto& d) { d.inflation_radius = -1.f; });
  rejects("label grid",
          [](auto& d) { d.base_label.reset(GridGeometry(Position(0.f, 0.f), 0.02f, 3, 3)); });
  rejects("occupancy grid", [](auto& d) { d.occupancy = GridLayer<std::uint64_t>(); });
  rejects("template sizes", [](auto& d) { d.window_height.pop_back(); });
  rejects("placements", [](auto& d) { d.placements.pop_back(); });
  rejects("window", [](auto& d) { d.objects[0].window_offset = d.window_distance.size(); });
  rejects("window rows", [](auto& d) { d.objects[0].window_rows = 0; });
  rejects("first placement", [](auto& d) { d.objects[0].first_placement = d.placements.size(); });
}

TEST(PredictionMapBuilder, RejectsBadParametersAndInputs) {
  PredictionMapBuilder::Parameters p;
  p.maps = 64;
  EXPECT_THROW(PredictionMapBuilder{p}, Error);
  p = {};
  p.time_step = 0.0;
  EXPECT_THROW(PredictionMapBuilder{p}, Error);
  p.time_step = 1e-9;  // a unit mistake (and map indices beyond any int)
  EXPECT_THROW(PredictionMapBuilder{p}, Error);
  p = {};
  p.uncertainty_scale = NAN;
  EXPECT_THROW(PredictionMapBuilder{p}, Error);
  p = {};
  p.inflation_radius = -0.1f;
  EXPECT_THROW(PredictionMapBuilder{p}, Error);
  const GridGeometry g(Position(0.f, 0.f), 0.02f, 10, 10);
  HeightGrid grid(g, 0.f);
  SegmentationResult seg;
  PredictionMapSet out;
  EXPECT_THROW(PredictionMapBuilder().build(grid, seg, {}, nullptr, 0.0, out), Error);
  seg.labels.reset(g, 1);
  seg.classes.reset(g, CellClass::Planar);
  EXPECT_THROW(PredictionMapBuilder().build(grid, seg, {}, nullptr, NAN, out), Error);
  PredictionMapBuilder().build(grid, seg, {}, nullptr, 1.0, out);
  EXPECT_EQ(out.mapCount(), 21);
  EXPECT_TRUE(out.objects().empty());
  EXPECT_TRUE(isFoothold(out, Sole{Position(0.1f, 0.1f), 0.f, 0.1f, 0.06f}, 5.0, 0.f));
}
