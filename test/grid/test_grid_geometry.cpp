#include <predmap/common/error.h>
#include <predmap/grid/grid_geometry.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

using predmap::Error;
using predmap::GridGeometry;
using predmap::Index;
using predmap::Position;

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(GridGeometry, WorldToCellAndBack) {
  const GridGeometry g(Position(1.f, -2.f), 0.5f, 4, 6);
  EXPECT_EQ(g.size(), 24u);
  EXPECT_FLOAT_EQ(g.length().x(), 3.f);
  EXPECT_FLOAT_EQ(g.length().y(), 2.f);
  Index i;
  ASSERT_TRUE(g.index(Position(1.f, -2.f), i));  // min corner belongs to cell (0, 0)
  EXPECT_EQ(i.row, 0);
  EXPECT_EQ(i.col, 0);
  ASSERT_TRUE(g.index(Position(2.7f, -0.9f), i));
  EXPECT_EQ(i.row, 2);  // row from y: (-0.9 + 2) / 0.5 = 2.2
  EXPECT_EQ(i.col, 3);  // col from x: (2.7 - 1) / 0.5 = 3.4
  const Position c = g.cellCentre(i);
  EXPECT_FLOAT_EQ(c.x(), 2.75f);
  EXPECT_FLOAT_EQ(c.y(), -0.75f);
  EXPECT_EQ(g.offset(i), 2u * 6u + 3u);
  for (int r = 0; r < g.rows(); ++r)
    for (int col = 0; col < g.cols(); ++col) {
      Index back;
      ASSERT_TRUE(g.index(g.cellCentre(Index(r, col)), back));
      EXPECT_EQ(back.row, r);
      EXPECT_EQ(back.col, col);
    }
}

// Index's fields are row and col (not Eigen's x and y, whose x was the row), and the few
// operations a bounding box needs work field by field.
TEST(Index, RowAndColArithmetic) {
  constexpr Index a(2, 7), b(5, -1);
  static_assert(Index::Zero() == Index(0, 0));
  EXPECT_EQ(a + b, Index(7, 6));
  EXPECT_EQ(b - a, Index(3, -8));
  EXPECT_EQ(a.min(b), Index(2, -1));
  EXPECT_EQ(a.max(b), Index(5, 7));
  EXPECT_EQ((a + b) / 2, Index(3, 3));
  EXPECT_EQ(a - 2, Index(0, 5));
  EXPECT_EQ(a + 1, Index(3, 8));
  EXPECT_NE(a, b);
}

TEST(GridGeometry, OutsideAndNonFinitePositionsHaveNoCell) {
  const GridGeometry g(Position(0.f, 0.f), 1.f, 2, 2);
  Index i(7, 7);
  EXPECT_FALSE(g.index(Position(2.f, 0.5f), i));  // max edge is exclusive
  EXPECT_FALSE(g.index(Position(-0.01f, 0.5f), i));
  EXPECT_FALSE(g.index(Position(0.5f, std::nanf("")), i));
  EXPECT_FALSE(g.index(Position(std::numeric_limits<float>::infinity(), 0.5f), i));
  EXPECT_EQ(i.row, 7);  // untouched
  EXPECT_FALSE(g.contains(Index(2, 0)));
  EXPECT_TRUE(g.contains(Index(1, 1)));
}

TEST(GridGeometry, CentredOnRobot) {
  const GridGeometry g = GridGeometry::centredOn(Position(3.f, 4.f), 0.02f, 200, 100);
  EXPECT_NEAR(g.origin().x(), 3.f - 1.f, 1e-6f);
  EXPECT_NEAR(g.origin().y(), 4.f - 2.f, 1e-6f);
  EXPECT_NEAR(g.centre().x(), 3.f, 1e-6f);
  EXPECT_NEAR(g.centre().y(), 4.f, 1e-6f);
}

TEST(GridGeometry, BadParametersNameThemselves) {
  EXPECT_NE(errorOf([] { GridGeometry(Position(0, 0), 0.f, 10, 10); }).find("resolution = 0"),
            std::string::npos);
  EXPECT_NE(errorOf([] { GridGeometry(Position(0, 0), -0.1f, 10, 10); }).find("resolution = -0.1"),
            std::string::npos);
  EXPECT_NE(errorOf([] { GridGeometry(Position(0, 0), std::nanf(""), 10, 10); }).find("resolution"),
            std::string::npos);
  EXPECT_NE(
      errorOf([] { GridGeometry(Position(0, 0), 1e-30f, 10, 10); }).find("in [0.0001, 1000] m"),
      std::string::npos);
  EXPECT_NE(errorOf([] { GridGeometry(Position(0, 0), 5e3f, 10, 10); }).find("resolution"),
            std::string::npos);
  EXPECT_NE(errorOf([] { GridGeometry(Position(0, 0), 0.1f, 0, 10); }).find("rows = 0"),
            std::string::npos);
  EXPECT_NE(errorOf([] { GridGeometry(Position(0, 0), 0.1f, 10, -3); }).find("cols = -3"),
            std::string::npos);
  EXPECT_NE(
      errorOf([] { GridGeometry(Position(std::nanf(""), 0), 0.1f, 10, 10); }).find("origin.x"),
      std::string::npos);
  EXPECT_NE(
      errorOf([] { GridGeometry::centredOn(Position(0, INFINITY), 0.1f, 10, 10); }).find("centre"),
      std::string::npos);
}

TEST(GridGeometry, CellLimitIsEnforcedAndConfigurable) {
  const std::string msg = errorOf([] { GridGeometry(Position(0, 0), 0.01f, 4097, 4096); });
  EXPECT_NE(msg.find("rows * cols = 16781312"), std::string::npos) << msg;
  EXPECT_NE(msg.find("max_cells = 16777216"), std::string::npos) << msg;
  EXPECT_NO_THROW(GridGeometry(Position(0, 0), 0.01f, 4096, 4096));
  EXPECT_THROW(GridGeometry(Position(0, 0), 0.01f, 100, 100, 9999), Error);
  EXPECT_NO_THROW(GridGeometry(Position(0, 0), 0.01f, 100, 100, 10000));
  // rows * cols is computed in 64 bits: no overflow into a small positive number.
  EXPECT_THROW(GridGeometry(Position(0, 0), 0.01f, 1 << 20, 1 << 20), Error);
}

}  // namespace
