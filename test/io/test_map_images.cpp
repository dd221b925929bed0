// The PNG renderings of a cycle (map_images.h) and of a plan (plan_image.h): exact colours
// on hand-made grids, and the prediction colours checked against the set's own occupancy.
#include <predmap/common/error.h>
#include <predmap/io/map_images.h>
#include <predmap/io/plan_image.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "planning/planning_helpers.h"

using namespace predmap;

namespace {

using Rgb = std::array<int, 3>;

// The pixel of grid cell (r, c): the image's row 0 is the grid's last row (+y up).
Rgb pixel(const RgbImage& img, int r, int c) {
  const std::uint8_t* p =
      &img.rgb[3 * (static_cast<std::size_t>(img.height - 1 - r) * img.width + c)];
  return {p[0], p[1], p[2]};
}

const GridGeometry kGeom(Position(0, 0), 0.1f, 2, 3);

}  // namespace

TEST(MapImages, ClassesHaveTheirColoursWithYUp) {
  ClassGrid classes(kGeom, CellClass::Unknown);
  classes(0, 0) = CellClass::Planar;
  classes(1, 2) = CellClass::NonPlanar;
  const RgbImage img = renderClasses(classes);
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  EXPECT_EQ(pixel(img, 0, 0), (Rgb{60, 170, 80}));
  EXPECT_EQ(pixel(img, 1, 2), (Rgb{200, 60, 50}));
  EXPECT_EQ(pixel(img, 0, 1), (Rgb{0, 0, 0}));
  // Row 0 of the grid is the image's bottom row.
  EXPECT_EQ(img.rgb[3 * (1 * 3 + 0) + 1], 170);
}

TEST(MapImages, EdgesDarkenTowardsZeroDistance) {
  ClassGrid classes(kGeom, CellClass::Planar);
  DistanceGrid dist(kGeom, 0.f);
  dist(0, 1) = 0.05f;  // half the radius
  dist(0, 2) = 0.5f;   // beyond it
  const RgbImage img = renderEdges(classes, dist, 0.1f);
  EXPECT_EQ(pixel(img, 0, 0), (Rgb{0, 0, 0}));
  EXPECT_EQ(pixel(img, 0, 1), (Rgb{30, 85, 40}));
  EXPECT_EQ(pixel(img, 0, 2), (Rgb{60, 170, 80}));
  EXPECT_THROW(renderEdges(classes, dist, 0.f), Error);
  EXPECT_THROW(renderEdges(classes, dist, NAN), Error);
  EXPECT_THROW(renderEdges(classes, DistanceGrid(GridGeometry(Position(0, 0), 0.1f, 3, 3)), 0.1f),
               Error);
}

TEST(MapImages, ObjectsHaveAColourPerTrackOverTheDimmedClasses) {
  ClassGrid classes(kGeom, CellClass::Planar);
  std::vector<Object> objects(3);
  objects[0].cell = Index(0, 0);
  objects[0].cells = {{0, 0, 0.1f}, {0, 1, 0.1f}};  // cells (0, 0) and (0, 1)
  objects[1].cell = Index(1, 2);
  objects[1].cells = {{0, 0, 0.2f}};
  objects[2].cell = Index(1, 0);
  objects[2].cells = {{0, 0, 0.2f}};
  const RgbImage img = renderObjects(classes, objects, {4, 9, 4});
  EXPECT_EQ(pixel(img, 1, 1), (Rgb{20, 56, 26}));  // floor: the planar colour, a third
  EXPECT_EQ(pixel(img, 0, 0), pixel(img, 0, 1));   // one object, one colour
  EXPECT_EQ(pixel(img, 0, 0), pixel(img, 1, 0));   // and one track's objects alike
  EXPECT_NE(pixel(img, 0, 0), pixel(img, 1, 2));   // another track's differs
  for (const auto& cell : {std::pair{0, 0}, std::pair{1, 2}}) {
    const Rgb p = pixel(img, cell.first, cell.second);
    EXPECT_GE(std::max({p[0], p[1], p[2]}), 250) << "bright, unlike the dimmed classes";
  }
  EXPECT_THROW(renderObjects(classes, objects, {1, 2}), Error);
  objects[1].cells[0].dc = 1;  // column 3 of a 3-column grid
  EXPECT_THROW(renderObjects(classes, objects, {4, 9, 4}), Error);
}

TEST(MapImages, PredictionsColourEachCellByItsFirstCoveringMap) {
  const auto set = predmap_test::observe(sim::crossingScenario(), 0.5);
  ASSERT_FALSE(set->objects().empty());
  const RgbImage img = renderPredictions(*set);
  const GridGeometry& g = set->geometry();
  ASSERT_EQ(img.width, g.cols());
  ASSERT_EQ(img.height, g.rows());
  const RgbImage classes = renderClasses(set->baseClasses());
  const int last = set->mapCount() - 1;
  int now = 0;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const std::uint64_t bits = set->occupancy(Index(r, c));
      const Rgb px = pixel(img, r, c);
      if (!bits) {  // the base map's class, dimmed to half
        const Rgb full = pixel(classes, r, c);
        ASSERT_EQ(px, (Rgb{full[0] / 2, full[1] / 2, full[2] / 2})) << r << " " << c;
        continue;
      }
      const int first = __builtin_ctzll(bits);
      if (first == 0) {
        EXPECT_EQ(px, (Rgb{230, 30, 30})) << r << " " << c;
        ++now;
      } else if (first == last) {
        EXPECT_EQ(px, (Rgb{40, 60, 220})) << r << " " << c;
      } else {  // between red and blue: never the base map's green or black
        EXPECT_NE(px, pixel(classes, r, c)) << r << " " << c;
      }
    }
  EXPECT_GT(now, 0);  // the objects where they are
}

TEST(MapImages, PlanFeetAreDrawnOverThePredictions) {
  const auto set = predmap_test::observe(sim::crossingScenario(), 0.5);
  Plan plan;
  plan.footsteps.push_back({Foot::Left, 1.0f, 0.1f, 0.f, 0.f, 0.0});
  plan.footsteps.push_back({Foot::Right, 1.0f, -0.1f, 0.f, 0.f, 0.0});
  plan.footsteps.push_back({Foot::Left, 50.f, 50.f, 0.f, 0.f, 0.8});  // outside: skipped
  const RgbImage base = renderPredictions(*set);
  const RgbImage img = renderPlan(*set, plan);
  const GridGeometry& g = set->geometry();
  Index left, right;
  ASSERT_TRUE(g.index(Position(1.0f, 0.1f), left));
  ASSERT_TRUE(g.index(Position(1.0f, -0.1f), right));
  EXPECT_EQ(pixel(img, left.row, left.col), (Rgb{230, 40, 230}));
  EXPECT_EQ(pixel(img, right.row, right.col), (Rgb{255, 255, 255}));
  // The rectangle is the foot's: 0.21 m along x, 0.13 m along y, nothing beyond.
  int changed = 0;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      if (pixel(img, r, c) == pixel(base, r, c)) continue;
      ++changed;
      const Position p = g.cellCentre(Index(r, c));
      EXPECT_LE(std::abs(p.x() - 1.0f), 0.105f + g.resolution()) << r << " " << c;
      EXPECT_LE(std::abs(std::abs(p.y()) - 0.1f), 0.065f + g.resolution()) << r << " " << c;
    }
  const float cells = (0.21f * 0.13f) / (g.resolution() * g.resolution());
  EXPECT_GT(changed, 2 * 0.7f * cells);
  EXPECT_LT(changed, 2 * 1.5f * cells);
}
