// forEachCellIn against a brute force over every cell, on random rectangles and grids.
#include <predmap/grid/oriented_rectangle.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace predmap;

namespace {

// Signed distance-like test of a point against r: how far inside (>= 0) or outside (< 0)
// its nearer side, in the rectangle's own axes.
float inside(const OrientedRectangle& r, const Position& p) {
  const Position d = p - r.centre;
  const float u = std::cos(r.yaw) * d.x() + std::sin(r.yaw) * d.y();
  const float v = -std::sin(r.yaw) * d.x() + std::cos(r.yaw) * d.y();
  return std::min(0.5f * r.length - std::abs(u), 0.5f * r.width - std::abs(v));
}

}  // namespace

TEST(OrientedRectangle, CellsMatchABruteForceOnRandomRectangles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  int compared = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const float res = 0.005f + 0.1f * uni(rng);
    const int rows = 1 + static_cast<int>(40 * uni(rng)),
              cols = 1 + static_cast<int>(40 * uni(rng));
    const GridGeometry g(Position(-1.f + 2.f * uni(rng), -1.f + 2.f * uni(rng)), res, rows, cols);
    OrientedRectangle r;
    // Centres in and around the grid (so some rectangles stick out of it), any yaw
    // (including the axis-aligned ones, where one axis has a zero x component).
    r.centre = g.origin() + Position((1.4f * uni(rng) - 0.2f) * cols * res,
                                     (1.4f * uni(rng) - 0.2f) * rows * res);
    r.yaw =
        trial % 10 == 0 ? static_cast<float>(M_PI / 2 * (trial / 10 % 4)) : 7.f * uni(rng) - 3.5f;
    r.length = (trial % 7 == 0 ? 0.3f : 12.f) * res * uni(rng);
    r.width = (trial % 5 == 0 ? 0.3f : 8.f) * res * uni(rng);
    std::set<std::pair<int, int>> got;
    int last_row = -1, last_col = -1;
    const int n = forEachCellIn(g, r, [&](const Index& i) {
      ASSERT_TRUE(g.contains(i));
      // Row by row, columns ascending.
      ASSERT_TRUE(i.row > last_row || (i.row == last_row && i.col > last_col));
      last_row = i.row, last_col = i.col;
      got.insert({i.row, i.col});
    });
    ASSERT_EQ(n, static_cast<int>(got.size()));
    // Every cell whose centre is inside by more than rounding is visited; none outside.
    const float eps =
        1e-4f * (1.f + r.length + r.width + std::abs(r.centre.x()) + std::abs(r.centre.y()));
    for (int row = 0; row < rows; ++row)
      for (int c = 0; c < cols; ++c) {
        const float in = inside(r, g.cellCentre(Index(row, c)));
        const bool visited = got.count({row, c}) > 0;
        if (in > eps) {
          EXPECT_TRUE(visited) << "trial " << trial << " cell " << row << " " << c;
        }
        if (in < -eps) {
          EXPECT_FALSE(visited) << "trial " << trial << " cell " << row << " " << c;
        }
        compared += std::abs(in) > eps;
      }
  }
  EXPECT_GT(compared, 100000);
}

TEST(OrientedRectangle, StopsWhenTheCallbackSaysSo) {
  const GridGeometry g(Position(0, 0), 0.1f, 10, 10);
  const OrientedRectangle r{Position(0.5f, 0.5f), 0.f, 0.6f, 0.6f};
  EXPECT_EQ(forEachCellIn(g, r, [](const Index&) {}), 36);
  int calls = 0;
  EXPECT_EQ(forEachCellIn(g, r, [&](const Index&) { return ++calls < 5; }), 5);
  EXPECT_EQ(calls, 5);
}

TEST(OrientedRectangle, DegenerateAndHugeRectangles) {
  const GridGeometry g(Position(0, 0), 0.1f, 10, 10);
  const auto count = [&](const OrientedRectangle& r) {
    return forEachCellIn(g, r, [](const Index&) {});
  };
  EXPECT_EQ(count({Position(0.5f, 0.5f), 0.f, 0.f, 0.f}), 0);  // a point between cell centres
  EXPECT_EQ(count({Position(0.55f, 0.55f), 0.4f, 0.01f, 0.01f}), 1);  // a speck around one
  EXPECT_EQ(count({Position(0.5f, 0.5f), NAN, 0.5f, 0.5f}), 0);
  EXPECT_EQ(count({Position(NAN, 0.5f), 0.f, 0.5f, 0.5f}), 0);
  EXPECT_EQ(count({Position(0.5f, 0.5f), 0.f, INFINITY, 0.5f}), 0);
  EXPECT_EQ(count({Position(0.5f, 0.5f), 0.f, -1.f, 0.5f}), 0);
  EXPECT_EQ(count({Position(0.5f, 0.5f), 0.3f, 1e30f, 1e30f}), 100);  // the whole grid, no overflow
  EXPECT_EQ(count({Position(1e30f, 0.5f), 0.f, 1.f, 1.f}), 0);        // far outside
  EXPECT_EQ(count({Position(-5.f, -5.f), 0.f, 1.f, 1.f}), 0);
  // insideOf: all four corners in the grid.
  EXPECT_TRUE((OrientedRectangle{Position(0.5f, 0.5f), 0.7f, 0.3f, 0.2f}).insideOf(g));
  EXPECT_FALSE((OrientedRectangle{Position(0.05f, 0.5f), 0.7f, 0.3f, 0.2f}).insideOf(g));
  EXPECT_FALSE((OrientedRectangle{Position(0.5f, 0.5f), NAN, 0.3f, 0.2f}).insideOf(g));
  const OrientedRectangle grown =
      OrientedRectangle{Position(0.5f, 0.5f), 0.f, 0.2f, 0.1f}.grown(0.05f);
  EXPECT_FLOAT_EQ(grown.length, 0.3f);
  EXPECT_FLOAT_EQ(grown.width, 0.2f);
  EXPECT_FLOAT_EQ((OrientedRectangle{Position(0, 0), 0.f, 0.2f, 0.1f}.grown(-1.f).width), 0.f);
}

TEST(OrientedRectangle, HullCellsMatchABruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(0.f, 1.f);
  const auto cross = [](const Position& o, const Position& a, const Position& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  int compared = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const GridGeometry g(Position(0, 0), 0.02f, 40, 50);
    // Two rectangles (a foot at the start and the end of a swing) or a random point set.
    std::vector<Position> pts;
    if (trial % 2 == 0) {
      const OrientedRectangle a{Position(0.2f + 0.6f * uni(rng), 0.2f + 0.4f * uni(rng)),
                                6.f * uni(rng), 0.27f, 0.19f};
      OrientedRectangle b = a;
      b.centre += Position(0.6f * uni(rng) - 0.3f, 0.6f * uni(rng) - 0.3f);
      b.yaw += 0.6f * uni(rng) - 0.3f;
      for (const auto& p : a.corners()) pts.push_back(p);
      for (const auto& p : b.corners()) pts.push_back(p);
    } else {
      const int n = 3 + static_cast<int>(10 * uni(rng));
      for (int i = 0; i < n; ++i)
        pts.push_back(Position(-0.1f + 1.2f * uni(rng), -0.1f + 1.f * uni(rng)));
    }
    std::set<std::pair<int, int>> got;
    forEachCellInHull(g, pts.data(), static_cast<int>(pts.size()), [&](const Index& i) {
      got.insert({i.row, i.col});
    });
    // Brute force: a centre is in the hull iff it lies left of every line through two of
    // the points that has all of them on its left (the hull's edges, counter-clockwise).
    for (int row = 0; row < g.rows(); ++row)
      for (int c = 0; c < g.cols(); ++c) {
        const Position q = g.cellCentre(Index(row, c));
        // margin: how far inside (> 0) or outside (< 0) the nearest edge q lies.
        float margin = INFINITY;
        for (std::size_t i = 0; i < pts.size(); ++i)
          for (std::size_t j = 0; j < pts.size(); ++j) {
            if (i == j) continue;
            const float len = (pts[j] - pts[i]).norm();
            if (len < 1e-6f) continue;
            bool edge = true;
            for (const Position& p : pts) edge = edge && cross(pts[i], pts[j], p) >= -1e-7f;
            if (edge) margin = std::min(margin, cross(pts[i], pts[j], q) / len);
          }
        const bool visited = got.count({row, c}) > 0;
        if (margin > 1e-4f) {
          EXPECT_TRUE(visited) << trial << " " << row << " " << c;
        }
        if (margin < -1e-4f) {
          EXPECT_FALSE(visited) << trial << " " << row << " " << c;
        }
        compared += std::abs(margin) > 1e-4f;
      }
  }
  EXPECT_GT(compared, 1000000);
  // Degenerate input covers nothing.
  const GridGeometry g(Position(0, 0), 0.1f, 10, 10);
  const Position line[3] = {Position(0.1f, 0.1f), Position(0.5f, 0.5f), Position(0.9f, 0.9f)};
  EXPECT_EQ(forEachCellInHull(g, line, 3, [](const Index&) {}), 0);
  const Position bad[3] = {Position(0.1f, 0.1f), Position(NAN, 0.5f), Position(0.9f, 0.2f)};
  EXPECT_EQ(forEachCellInHull(g, bad, 3, [](const Index&) {}), 0);
  const Position square[4] = {Position(0.f, 0.f), Position(1.f, 0.f), Position(1.f, 1.f),
                              Position(0.f, 1.f)};
  EXPECT_EQ(forEachCellInHull(g, square, 4, [](const Index&) {}), 100);
}
