#include <predmap/common/error.h>
#include <predmap/filters/hole_filling.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace predmap;

namespace {

const float kNaN = HeightGrid::kUnknown;

HeightGrid slope(int rows, int cols) {
  HeightGrid g(GridGeometry(Position(0.f, 0.f), 0.02f, rows, cols));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) g(r, c) = 0.001f * c + 0.002f * r;
  return g;
}

TEST(HoleFilling, BridgesSparseStripesExactlyOnAPlane) {
  HeightGrid g = slope(20, 20);
  const HeightGrid truth = g;
  for (int r = 0; r < 20; ++r)
    for (int c = 1; c < 19; c += 2) g(r, c) = kNaN;  // every other column, as far rays leave
  g(10, 10) = kNaN;                                  // a run of 3 in row 10: cols 9..11
  HoleFilling holes;
  const std::size_t filled = holes.fill(g);
  EXPECT_EQ(filled, 20u * 9u + 1u);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 19; ++c) EXPECT_NEAR(g(r, c), truth(r, c), 1e-6f) << r << " " << c;
}

TEST(HoleFilling, NeverExtrapolatesNorBridgesLongGapsOrSteps) {
  HeightGrid g = slope(10, 20);
  for (int r = 0; r < 10; ++r) g(r, 0) = g(r, 19) = kNaN;  // the border: no far side
  for (int c = 5; c < 9; ++c) g(4, c) = kNaN;              // 4 cells: longer than max_gap 3
  for (int r = 0; r < 10; ++r) g(r, 5) = kNaN;             // a column gap, 1 wide ...
  for (int r = 0; r < 10; ++r) g(r, 6) += 0.2f;            // ... beside a 0.2 m step
  for (int r = 0; r < 10; ++r) g(r, 7) += 0.2f;
  const HeightGrid before = g;
  HoleFilling holes;
  holes.fill(g);
  for (int r = 0; r < 10; ++r) {
    EXPECT_TRUE(std::isnan(g(r, 0)));
    EXPECT_TRUE(std::isnan(g(r, 19)));
  }
  // Column 5 between the floor (col 4) and the raised cols 6-7: no row bridge; only rows
  // where a column bridge exists (none: the whole column is unknown) -> stays unknown.
  for (int r = 0; r < 10; ++r) EXPECT_TRUE(std::isnan(g(r, 5))) << r;
  // Row 4's run of 4 unknown (5..8) is too long along the row; cols 6..8 bridge vertically.
  EXPECT_NEAR(g(4, 6), 0.5f * (before(3, 6) + before(5, 6)), 1e-6f);
  EXPECT_NEAR(g(4, 8), 0.5f * (before(3, 8) + before(5, 8)), 1e-6f);
}

TEST(HoleFilling, ShorterSpanWinsEqualSpansAverage) {
  HeightGrid g(GridGeometry(Position(0.f, 0.f), 0.02f, 7, 7), 0.f);
  for (int k = 0; k < 7; ++k) g(3, k) = 0.f;
  g(3, 3) = kNaN;
  g(2, 3) = 0.02f, g(4, 3) = 0.02f;  // vertical neighbours higher, horizontal at 0: same span
  HoleFilling holes;
  holes.fill(g);
  EXPECT_NEAR(g(3, 3), 0.5f * (0.f + 0.02f), 1e-6f);
  g(3, 3) = kNaN;
  g(3, 2) = kNaN;  // horizontal span now 3, vertical 2: vertical wins
  holes.fill(g);
  EXPECT_NEAR(g(3, 3), 0.02f, 1e-6f);
}

TEST(HoleFilling, ParametersAndOff) {
  HoleFilling::Parameters p;
  p.max_gap = 0;
  HoleFilling off(p);
  HeightGrid g = slope(5, 5);
  g(2, 2) = kNaN;
  EXPECT_EQ(off.fill(g), 0u);
  EXPECT_TRUE(std::isnan(g(2, 2)));
  p.max_gap = 65;
  EXPECT_THROW(HoleFilling{p}, Error);
  p.max_gap = 3;
  p.max_step = NAN;
  EXPECT_THROW(HoleFilling{p}, Error);
  HeightGrid empty;
  EXPECT_EQ(HoleFilling().fill(empty), 0u);
}

}  // namespace
