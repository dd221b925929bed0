#include <predmap/common/error.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/pcl_labels.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/top_view.h>

#include "eval/noise_robustness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <utility>

using namespace predmap;

namespace {

const GridGeometry kGeom(Position(0.f, 0.f), 0.02f, 60, 80);

SegmentationResult segmentGrid(const HeightGrid& g, PlanarSegmentation::Parameters p = {}) {
  NormalGrid n;
  GridNormals().compute(g, n);
  SegmentationResult out;
  PlanarSegmentation(p).segment(g, n, out);
  return out;
}

HeightGrid topView(const sim::Scene& s, const GridGeometry& g) {
  return sim::renderTopView(s, g).heights;
}

// Normals pointing straight up everywhere (tests then tilt the cells they need).
NormalGrid levelNormals(const GridGeometry& g) {
  NormalGrid n(g);
  n.nx.data().setZero();
  n.ny.data().setZero();
  n.nz.data().setOnes();
  return n;
}

// Random scene `seed`'s map `seed` at 2 cm through the noise protocol (issue 16 item 5).
::testing::AssertionResult robustRandomMapAt2cm(std::uint32_t seed) {
  std::string why;
  if (predmap_eval::NoiseRobustness(sim::randomScenario(seed), {}).robust(0.02f, seed, &why))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "map " << seed << ": " << why;
}

TEST(PlanarSegmentation, FlatFloorIsOnePlanarSegmentBorderIncluded) {
  const HeightGrid g(kGeom, 0.25f);
  const SegmentationResult r = segmentGrid(g);
  ASSERT_EQ(r.segments.size(), 1u);
  const Segment& s = r.segments[0];
  EXPECT_EQ(s.id, 1u);
  EXPECT_EQ(s.cls, CellClass::Planar);
  EXPECT_EQ(s.cell_count, kGeom.size());  // border cells (no normal) attach as leaves
  EXPECT_NEAR(s.area, kGeom.size() * 0.0004f, 1e-6f);
  EXPECT_NEAR(s.plane[2], 1.f, 1e-6f);
  EXPECT_NEAR(s.plane[3], -0.25f, 1e-5f);
  EXPECT_NEAR(s.deviation, 0.f, 1e-5f);
  EXPECT_NEAR(s.centroid.x(), 0.8f, 1e-4f);
  EXPECT_NEAR(s.centroid.z(), 0.25f, 1e-5f);
  EXPECT_EQ(s.min_cell.row, 0);
  EXPECT_EQ(s.max_cell.col, 79);
  EXPECT_TRUE((r.labels.data() == 1u).all());
  EXPECT_TRUE((r.classes.data() == CellClass::Planar).all());
}

TEST(PlanarSegmentation, BoxTopIsSeparateFromTheFloor) {
  sim::Scene s;
  s.objects.push_back(sim::Primitive::box({0.8f, 0.6f, 0.05f}, {0.4f, 0.3f, 0.1f}));
  const HeightGrid g = topView(s, kGeom);
  const SegmentationResult r = segmentGrid(g);
  const std::uint32_t floor = r.labels(2, 2), top = r.labels(30, 40);
  ASSERT_NE(floor, 0u);
  ASSERT_NE(top, 0u);
  EXPECT_NE(floor, top);
  EXPECT_EQ(r.segments[floor - 1].cls, CellClass::Planar);
  EXPECT_EQ(r.segments[top - 1].cls, CellClass::Planar);
  EXPECT_NEAR(r.segments[top - 1].centroid.z(), 0.1f, 1e-5f);
  // No cell of the floor is on the box, none of the top off it.
  for (int i = 0; i < g.data().size(); ++i) {
    const std::uint32_t l = r.labels.data().data()[i];
    if (l == floor) {
      ASSERT_NEAR(g.data().data()[i], 0.f, 1e-5f);
    } else if (l == top) {
      ASSERT_NEAR(g.data().data()[i], 0.1f, 1e-5f);
    }
  }
  // Every known cell has a segment; ids are dense.
  EXPECT_TRUE((r.labels.data() > 0u).all());
  for (std::size_t k = 0; k < r.segments.size(); ++k) EXPECT_EQ(r.segments[k].id, k + 1);
}

TEST(PlanarSegmentation, BigBallBecomesNonPlanar) {
  sim::Scene s;
  s.objects.push_back(sim::Primitive::sphere({0.8f, 0.6f, 0.5f}, 0.5f));
  const GridGeometry g(Position(0.f, 0.f), 0.02f, 60, 80);
  const sim::TopView v = sim::renderTopView(s, g);
  const SegmentationResult r = segmentGrid(v.heights);
  std::size_t ball = 0, ball_planar = 0;
  for (int i = 0; i < v.labels.data().size(); ++i)
    if (v.labels.data().data()[i] == 1) {
      ++ball;
      ball_planar += r.classes.data().data()[i] == CellClass::Planar;
    }
  ASSERT_GT(ball, 1000u);
  EXPECT_EQ(ball_planar, 0u);
  // Its top cap was grown as one region and rejected by its plane deviation.
  const Segment& cap = r.segments[r.labels(30, 40) - 1];
  EXPECT_EQ(cap.cls, CellClass::NonPlanar);
  EXPECT_GT(cap.cell_count, 200u);
  EXPECT_GT(cap.deviation, 0.02f);
}

TEST(PlanarSegmentation, SlightlyCurvedRegionStaysOneSegment) {
  // A cylinder-like bend of radius 10 m over 1.6 m: normals turn by 9 degrees in all.
  HeightGrid g(kGeom);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const float x = kGeom.cellCentre(Index(r, c)).x() - 0.8f;
      g(r, c) = 10.f - std::sqrt(100.f - x * x);
    }
  const SegmentationResult r = segmentGrid(g);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].cls, CellClass::Planar);
}

TEST(PlanarSegmentation, SteepSlopeIsNotPlanar) {
  HeightGrid g(kGeom);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c)
      g(r, c) = 1.2f * kGeom.cellCentre(Index(r, c)).x();  // 50 deg
  const SegmentationResult r = segmentGrid(g);
  EXPECT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].cls, CellClass::NonPlanar);
  EXPECT_NEAR(r.segments[0].plane[0], -1.2f / std::sqrt(1.f + 1.44f), 1e-4f);
}

TEST(PlanarSegmentation, SmallFlatPatchesAreNotFootholds) {
  sim::Scene s;
  s.objects.push_back(sim::Primitive::box({0.8f, 0.6f, 0.3f}, {0.1f, 0.1f, 0.3f}));  // 5x5 cells
  const SegmentationResult r = segmentGrid(topView(s, kGeom));
  EXPECT_EQ(r.classes(30, 40), CellClass::NonPlanar);
}

// Issue 16 item 5: a 0.18 m post's top grows to fewer than min_planar_cells once the rim
// normals are left out, yet it is a plateau (its rim falls to the floor) and stays planar.
TEST(PlanarSegmentation, SmallPostTopsArePlanarPlateaus) {
  sim::Scene s;
  s.objects.push_back(sim::Primitive::cylinder({0.8f, 0.6f, 0.2f}, 0.09f, 0.4f));
  const SegmentationResult r = segmentGrid(topView(s, kGeom));
  const Segment& top = r.segments[r.labels(30, 40) - 1];
  EXPECT_LT(top.cell_count, 50u);
  EXPECT_GE(top.cell_count, 12u);
  EXPECT_EQ(top.cls, CellClass::Planar);
  PlanarSegmentation::Parameters off;
  off.min_plateau_cells = 0;  // the rule off: too small to be planar
  EXPECT_EQ(segmentGrid(topView(s, kGeom), off).classes(30, 40), CellClass::NonPlanar);
}

// A small raised patch tilted by 30 degrees (a ball's flank, a top carved at a grazing
// angle) is not a level plateau: non-planar, unless the tilt allowed is raised.
TEST(PlanarSegmentation, TiltedSmallPlateausAreNotPlanar) {
  HeightGrid g(kGeom, 0.f);
  for (int r = 26; r < 34; ++r)
    for (int c = 36; c < 44; ++c)
      g(r, c) = 0.3f + std::tan(30.f * static_cast<float>(M_PI) / 180.f) * 0.02f * (c - 36);
  const SegmentationResult r = segmentGrid(g);
  const Segment& patch = r.segments[r.labels(30, 40) - 1];
  ASSERT_LT(patch.cell_count, 50u);
  ASSERT_GE(patch.cell_count, 12u);
  EXPECT_EQ(patch.cls, CellClass::NonPlanar);
  PlanarSegmentation::Parameters p;
  p.plateau_max_tilt_deg = 40.f;
  EXPECT_EQ(segmentGrid(g, p).classes(30, 40), CellClass::Planar);
}

// Patches of a noisy floor that grew apart from it are not plateaus: nothing small is planar.
TEST(PlanarSegmentation, FloorNoisePatchesAreNotPlateaus) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    HeightGrid noisy = sim::renderTopView(sim::Scene(), kGeom, 0.025f, seed).heights, filtered;
    MedianFilter3x3().filter(noisy, filtered);
    const SegmentationResult r = segmentGrid(filtered);
    for (const Segment& seg : r.segments)
      if (seg.cls == CellClass::Planar) {
        EXPECT_GE(seg.cell_count, 50u) << "seed " << seed;
      }
  }
}

// A 5 cm step on the 2 cm grid: with 1 cm of noise one edge cell joined its top to the floor
// (random scene 70, noise seed 70). The top is split off as its own planar segment.
TEST(PlanarSegmentation, ALowStepsTopIsSplitFromTheFloor) {
  PlanarSegmentation::Parameters p;
  predmap_eval::NoiseRobustness scene(sim::randomScenario(70), p);
  std::string why;
  EXPECT_TRUE(scene.robust(0.01f, 70, &why)) << why;
  p.min_plateau_cells = 0;  // no split: the step's top is in the floor segment
  predmap_eval::NoiseRobustness without(sim::randomScenario(70), p);
  EXPECT_FALSE(without.robust(0.01f, 70, &why));
  EXPECT_NE(why.find("in the floor segment"), std::string::npos) << why;
}

// How many of random scenes `maps` (noise seed = scene) are robust at 2.5 cm with the
// default parameters and with `off`; each failure with the defaults is reported.
std::pair<int, int> robustAt2p5cm(std::initializer_list<std::uint32_t> maps,
                                  const PlanarSegmentation::Parameters& off) {
  int robust = 0, robust_off = 0;
  std::string why;
  for (const std::uint32_t k : maps) {
    const sim::Scenario sc = sim::randomScenario(k);
    const bool ok = predmap_eval::NoiseRobustness(sc, {}).robust(0.025f, k, &why);
    EXPECT_TRUE(ok) << "map " << k << ": " << why;
    robust += ok;
    robust_off += predmap_eval::NoiseRobustness(sc, off).robust(0.025f, k);
  }
  return {robust, robust_off};
}

// Noise tilts a few normals of a flat top past grow_angle, so the top grows from two seeds
// into two regions (two planar halves, or a region and a remnant under min_planar_cells):
// random scenes 449, 556, 600 and 926 at 2.5 cm. Joined again, each top is one planar
// segment; without the step at least three of the four are not.
TEST(PlanarSegmentation, ATopThatGrewInTwoPartsIsOneSegment) {
  PlanarSegmentation::Parameters off;
  off.coplanar_ratio = 0.f;
  const auto [robust, robust_off] = robustAt2p5cm({449u, 556u, 600u, 926u}, off);
  EXPECT_EQ(robust, 4);
  EXPECT_LE(robust_off, 1);
}

// Two flat regions that touch (the normals given by hand: the right half's tilted 30
// degrees, past grow_angle) are one region when their heights agree and two when a step
// of 1.5 cm parts them, although one plane (a union's deviation of under 1 cm) would fit
// them both within max_deviation.
TEST(PlanarSegmentation, RegionsAStepApartStayApart) {
  const GridGeometry geom(Position(0.f, 0.f), 0.02f, 40, 40);
  NormalGrid n = levelNormals(geom);
  n.nx.data().rightCols(20).setConstant(0.5f);
  n.nz.data().rightCols(20).setConstant(std::sqrt(0.75f));
  PlanarSegmentation::Parameters off;
  off.coplanar_ratio = 0.f;
  for (const float step : {0.f, 0.002f, 0.015f}) {
    HeightGrid g(geom, 0.f);
    g.data().rightCols(20).setConstant(step);
    SegmentationResult r;
    PlanarSegmentation().segment(g, n, r);
    const bool one = r.labels(20, 5) == r.labels(20, 35);
    EXPECT_EQ(one, step < 0.005f) << step;
    EXPECT_EQ(r.classes(20, 5), CellClass::Planar) << step;
    EXPECT_EQ(r.classes(20, 35), CellClass::Planar) << step;
    PlanarSegmentation(off).segment(g, n, r);
    EXPECT_NE(r.labels(20, 5), r.labels(20, 35)) << step;  // they touch, grown apart
  }
}

// A small top that noise split into two regions, each under min_planar_cells (random scene
// 3340 at 2 cm: a post's top grew into 47 cells and a 13-cell remnant 1.3 cm off their
// plane, twice the larger deviation). Hand-made: a 7 x 8 top 10 cm above the floor, its
// halves' normals 30 degrees apart (and the floor's 30 degrees from both), a checkerboard of
// +-4 mm on the heights and a 1 cm step between the halves (2.5 deviations): small, they
// join within on_plane_ratio deviations and are one planar top; large enough to be planar
// on their own (min_planar_cells 20), the step keeps them apart (coplanar_ratio 2).
TEST(PlanarSegmentation, TwoSmallPartsOfATopJoinWithinTheOnPlaneTolerance) {
  const GridGeometry geom(Position(0.f, 0.f), 0.02f, 30, 30);
  NormalGrid n(geom);
  n.ny.data().setZero();
  n.nx.data().setConstant(-0.5f);  // the floor
  n.nz.data().setConstant(std::sqrt(0.75f));
  HeightGrid g(geom, 0.f);
  for (int r = 10; r <= 16; ++r)
    for (int c = 10; c <= 17; ++c) {
      const bool right = c >= 14;
      n.nx(r, c) = right ? 0.5f : 0.f;
      n.nz(r, c) = right ? std::sqrt(0.75f) : 1.f;
      g(r, c) = 0.1f + (right ? 0.01f : 0.f) + ((r + c) % 2 ? 0.004f : -0.004f);
    }
  SegmentationResult r;
  PlanarSegmentation().segment(g, n, r);
  EXPECT_EQ(r.labels(13, 11), r.labels(13, 16));
  EXPECT_EQ(r.classes(13, 11), CellClass::Planar);
  EXPECT_NE(r.labels(13, 11), r.labels(2, 2));
  PlanarSegmentation::Parameters large;
  large.min_planar_cells = 20;
  PlanarSegmentation(large).segment(g, n, r);
  EXPECT_NE(r.labels(13, 11), r.labels(13, 16));
  EXPECT_EQ(r.classes(13, 11), CellClass::Planar);
  EXPECT_EQ(r.classes(13, 16), CellClass::Planar);
  EXPECT_TRUE(robustRandomMapAt2cm(3340u));
}

// A small post's top with no seed at all (random scene 7156 at 2 cm: a 17 cm post whose
// 3x3 normals scatter by 30-60 degrees): step 7 grows it with a stray rim cell into one
// non-planar segment. Hand-made: normals tilted 35 degrees in a checkerboard (70 degrees
// between neighbours: no seed), an 8 x 8 top 10 cm high with +-3 mm on its heights and one
// rim cell at 4 cm: the top becomes one planar segment, the rim cell stays out of it. A
// cap that bulges 6 cm (a ball's, deviation 1.7 cm) on the same normals stays non-planar.
TEST(PlanarSegmentation, ASeedlessFlatTopIsPlanarAndABallsCapIsNot) {
  const GridGeometry geom(Position(0.f, 0.f), 0.02f, 30, 30);
  const auto scattered = [&](NormalGrid& n, int r, int c) {
    n.nx(r, c) = (r + c) % 2 ? 0.5736f : -0.5736f;  // sin 35 degrees
    n.nz(r, c) = 0.8192f;
  };
  NormalGrid n = levelNormals(geom);
  HeightGrid g(geom, 0.f);
  for (int r = 10; r <= 17; ++r)
    for (int c = 10; c <= 17; ++c) {
      scattered(n, r, c);
      g(r, c) = 0.1f + ((r * 3 + c) % 2 ? 0.003f : -0.003f);
    }
  scattered(n, 9, 13);
  g(9, 13) = 0.04f;
  SegmentationResult r;
  PlanarSegmentation().segment(g, n, r);
  ASSERT_NE(r.labels(13, 13), 0u);
  EXPECT_EQ(r.classes(13, 13), CellClass::Planar);
  EXPECT_EQ(r.segments[r.labels(13, 13) - 1].cell_count, 64u);
  EXPECT_NE(r.labels(9, 13), r.labels(13, 13));
  EXPECT_EQ(r.classes(9, 13), CellClass::NonPlanar);
  PlanarSegmentation::Parameters off;
  off.min_plateau_cells = 0;
  PlanarSegmentation(off).segment(g, n, r);
  EXPECT_EQ(r.classes(13, 13), CellClass::NonPlanar);

  HeightGrid cap(geom, 0.f);
  NormalGrid m = levelNormals(geom);
  for (int r0 = 9; r0 <= 19; ++r0)
    for (int c = 9; c <= 19; ++c) {
      const float q = static_cast<float>((r0 - 14) * (r0 - 14) + (c - 14) * (c - 14));
      if (q > 25.f) continue;
      scattered(m, r0, c);
      cap(r0, c) = 0.1f + 0.06f * (1.f - q / 25.f);
    }
  PlanarSegmentation().segment(cap, m, r);
  ASSERT_NE(r.labels(14, 14), 0u);
  EXPECT_EQ(r.classes(14, 14), CellClass::NonPlanar);
  EXPECT_LE(r.segments[r.labels(14, 14) - 1].deviation, 0.02f);  // the fit alone would pass
  EXPECT_TRUE(robustRandomMapAt2cm(7156u));
}

// The floor grows into a low step's rim where noise leaves the rim's normals near the
// floor's (random scenes 795, 6035 and 6185 at 2 cm: boxes 6-7 cm tall). Hand-made normals:
// the floor vertical, the rim cells (rows 10-14 of column 30) 10 degrees off it, the step's
// top 30 degrees the other way, so that the rim grows with the floor but not with the top.
TEST(PlanarSegmentation, AStepsRimThatTheFloorGrewIntoGoesToTheStep) {
  const GridGeometry geom(Position(0.f, 0.f), 0.02f, 40, 40);
  NormalGrid n = levelNormals(geom);
  const float rim = 10.f * static_cast<float>(M_PI) / 180.f,
              top = -30.f * static_cast<float>(M_PI) / 180.f;
  n.nx.data().rightCols(10).setConstant(std::sin(top));
  n.nz.data().rightCols(10).setConstant(std::cos(top));
  for (int r = 10; r < 15; ++r) n.nx(r, 30) = std::sin(rim), n.nz(r, 30) = std::cos(rim);
  HeightGrid g(geom, 0.f);
  g.data().rightCols(10).setConstant(0.06f);
  PlanarSegmentation::Parameters off;
  off.on_plane_ratio = 0.f;
  SegmentationResult with, without;
  PlanarSegmentation().segment(g, n, with);
  PlanarSegmentation(off).segment(g, n, without);
  const std::uint32_t floor = with.labels(20, 5), step = with.labels(20, 35);
  ASSERT_NE(floor, step);
  for (int r = 10; r < 15; ++r) {
    EXPECT_EQ(without.labels(r, 30), without.labels(20, 5)) << r;  // the floor grew into it
    EXPECT_EQ(with.labels(r, 30), step) << r;
  }
  EXPECT_EQ(with.classes(20, 5), CellClass::Planar);
  EXPECT_EQ(with.classes(20, 35), CellClass::Planar);
  // Both planes are fitted without the moved cells: the floor level again, the step whole.
  const Segment& f = with.segments[floor - 1];
  const Segment& t = with.segments[step - 1];
  EXPECT_EQ(f.cell_count, 30u * 40u);
  EXPECT_EQ(t.cell_count, 10u * 40u);
  EXPECT_LT(f.deviation, 1e-4f);
  EXPECT_NEAR(f.centroid.z(), 0.f, 1e-5f);
  EXPECT_EQ(f.max_cell.col, 29);
  EXPECT_EQ(t.min_cell.col, 30);
  EXPECT_EQ(t.min_cell.row, 0);
  std::size_t cells = 0;
  for (const Segment& s : with.segments) {
    for (std::uint32_t k = 0; k < s.cell_count; ++k)
      EXPECT_EQ(with.labels.data().data()[with.cells[s.first_cell + k]], s.id);
    cells += s.cell_count;
  }
  EXPECT_EQ(cells, with.cells.size());
  // A slanted face (25 degrees) is no step's top: where it meets the floor, cells stay.
  for (int c = 30; c < 40; ++c)
    for (int r = 0; r < 40; ++r) g(r, c) = 0.06f + std::tan(0.4363f) * 0.02f * (c - 30);
  PlanarSegmentation().segment(g, n, with);
  ASSERT_NE(with.labels(20, 5), with.labels(20, 35));
  EXPECT_EQ(with.classes(20, 35), CellClass::Planar);
  for (int r = 10; r < 15; ++r) EXPECT_EQ(with.labels(r, 30), with.labels(20, 5)) << r;
}

// Under noise a few cells inside a top have normals tilted past grow_angle from all their
// neighbours', or past max_slope: no region takes them, and the rim's non-planar segment
// would (random scenes 271, 756, 930 and 945 at 2.5 cm). Cells on the top's plane join it.
TEST(PlanarSegmentation, CellsOnAPlanarTopsPlaneJoinIt) {
  PlanarSegmentation::Parameters off;
  off.on_plane_ratio = 0.f;
  const auto [robust, robust_off] = robustAt2p5cm({271u, 756u, 930u, 945u}, off);
  EXPECT_EQ(robust, 4);
  EXPECT_LE(robust_off, 1);
}

// An edge cell lies off the top's plane: with the step on, a box's planar top still ends
// inside its outline (its rim stays non-planar), on an exact top view and under noise.
TEST(PlanarSegmentation, OnPlaneCellsNeverReachOverAnEdge) {
  sim::Scene s;
  s.objects.push_back(sim::Primitive::box({0.8f, 0.6f, 0.1f}, {0.4f, 0.3f, 0.2f}));
  for (const float sigma : {0.f, 0.015f}) {
    HeightGrid noisy = sim::renderTopView(s, kGeom, sigma, 5).heights, filtered;
    MedianFilter3x3().filter(noisy, filtered);
    const SegmentationResult r = segmentGrid(filtered);
    const std::uint32_t top = r.labels(30, 40);
    ASSERT_NE(top, 0u);
    EXPECT_EQ(r.segments[top - 1].cls, CellClass::Planar) << sigma;
    // The box spans x in [0.6, 1.0), y in [0.45, 0.75): columns 30-49, rows 22-37.
    const Segment& t = r.segments[top - 1];
    EXPECT_GE(t.min_cell.col, 30) << sigma;
    EXPECT_LE(t.max_cell.col, 49) << sigma;
    EXPECT_GE(t.min_cell.row, 22) << sigma;
    EXPECT_LE(t.max_cell.row, 37) << sigma;
    for (auto it = r.cellsBegin(t); it != r.cellsEnd(t); ++it)
      ASSERT_NEAR(filtered.data().data()[*it], 0.2f, 0.06f) << sigma;
  }
}

TEST(PlanarSegmentation, UnknownInfiniteAndTinyGrids) {
  HeightGrid unknown(kGeom);
  SegmentationResult r = segmentGrid(unknown);
  EXPECT_TRUE(r.segments.empty());
  EXPECT_TRUE((r.classes.data() == CellClass::Unknown).all());
  HeightGrid one(GridGeometry(Position(0, 0), 0.1f, 1, 1), 0.5f);
  r = segmentGrid(one);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].cls, CellClass::NonPlanar);
  EXPECT_EQ(r.segments[0].cell_count, 1u);
  HeightGrid inf(kGeom, 0.f);
  inf(10, 10) = INFINITY;
  inf(20, 20) = -INFINITY;
  r = segmentGrid(inf);
  EXPECT_EQ(r.labels(10, 10), 0u);
  EXPECT_EQ(r.classes(20, 20), CellClass::Unknown);
  EXPECT_EQ(r.classes(40, 40), CellClass::Planar);
  // A half-unknown grid: the known half is one planar segment, up to the hole.
  HeightGrid half(kGeom, 0.f);
  half.data().rightCols(40).setConstant(HeightGrid::kUnknown);
  r = segmentGrid(half);
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.segments[0].cell_count, 60u * 40u);
}

TEST(PlanarSegmentation, BadParametersAndMismatchedNormals) {
  PlanarSegmentation::Parameters p;
  p.grow_angle_deg = 0.f;
  try {
    PlanarSegmentation seg(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("grow_angle_deg = 0"), std::string::npos);
  }
  p = {};
  p.min_planar_cells = 0;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.max_deviation = NAN;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.min_plateau_cells = -1;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.plateau_step = 0.f;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.plateau_reach = INFINITY;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.plateau_rim_share = 1.5f;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.plateau_max_tilt_deg = 0.f;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.coplanar_ratio = -1.f;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.coplanar_floor = NAN;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.on_plane_ratio = INFINITY;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  p = {};
  p.step_parallel_deg = NAN;
  EXPECT_THROW(PlanarSegmentation seg(p), Error);
  NormalGrid n(GridGeometry(Position(0, 0), 0.02f, 10, 10));
  SegmentationResult out;
  EXPECT_THROW(PlanarSegmentation().segment(HeightGrid(kGeom), n, out), Error);
}

TEST(PlanarSegmentation, PclFormsMatch) {
  sim::Scene s;
  s.objects.push_back(sim::Primitive::box({0.8f, 0.6f, 0.05f}, {0.4f, 0.3f, 0.1f}));
  const SegmentationResult r = segmentGrid(topView(s, kGeom));
  pcl::PointCloud<pcl::Label> labels;
  std::vector<pcl::PointIndices> indices;
  toPcl(r, labels, indices);
  ASSERT_EQ(labels.width, 80u);
  ASSERT_EQ(labels.height, 60u);
  ASSERT_EQ(indices.size(), r.segments.size());
  std::size_t total = 0;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    total += indices[k].indices.size();
    for (const int i : indices[k].indices) ASSERT_EQ(labels[i].label, k + 1);
  }
  EXPECT_EQ(total, kGeom.size());
}

// The paper's protocol at its 1.5 cm and at our 2.0 cm goal, on 200 maps each.
TEST(PlanarSegmentation, NoiseRobustnessAt1p5And2cm) {
  predmap_eval::NoiseRobustness eval;
  for (const float sigma : {0.015f, 0.02f}) {
    int ok = 0;
    std::string why;
    for (std::uint32_t k = 1; k <= 200; ++k) ok += eval.robust(sigma, k, &why);
    EXPECT_EQ(ok, 200) << "sigma " << sigma << ", last failure: " << why;
  }
}

// The same protocol on random scenes (posts from 0.16 m across, 5 cm steps; issue 16
// item 5): 200 maps at 2.0 cm, each its own scene.
TEST(PlanarSegmentation, NoiseRobustnessOnRandomScenesAt2cm) {
  int ok = 0;
  std::string why;
  for (std::uint32_t k = 1; k <= 200; ++k)
    ok += predmap_eval::NoiseRobustness(sim::randomScenario(k), {}).robust(0.02f, k, &why);
  EXPECT_EQ(ok, 200) << "last failure: " << why;
}

}  // namespace
