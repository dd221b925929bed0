#include <predmap/filters/grid_cloud.h>
#include <predmap/filters/median_filter_3x3.h>

#include <pcl/filters/median_filter.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace predmap;

namespace {

const GridGeometry kGeom(Position(0, 0), 0.02f, 40, 50);

HeightGrid randomGrid(unsigned seed, float unknown_fraction) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  HeightGrid g(kGeom);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c)
      g(r, c) =
          u(rng) < unknown_fraction ? HeightGrid::kUnknown : std::round(u(rng) * 50.f) * 0.01f;
  return g;
}

// pcl::MedianFilter on the organized form, with no limit on how far a value may move.
HeightGrid pclMedian(const HeightGrid& in) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  toPointCloud(in, *cloud);
  pcl::MedianFilter<pcl::PointXYZ> mf;
  mf.setInputCloud(cloud);
  mf.setWindowSize(3);
  mf.setMaxAllowedMovement(std::numeric_limits<float>::max());
  pcl::PointCloud<pcl::PointXYZ> out;
  mf.filter(out);
  return fromPointCloud(out, in.geometry());
}

void expectEqualGrids(const HeightGrid& a, const HeightGrid& b) {
  for (int r = 0; r < a.rows(); ++r)
    for (int c = 0; c < a.cols(); ++c) {
      if (std::isnan(b(r, c)))
        ASSERT_TRUE(std::isnan(a(r, c))) << r << "," << c;
      else
        ASSERT_EQ(a(r, c), b(r, c)) << r << "," << c;
    }
}

TEST(MedianFilter3x3, KeepsAStepEdgeExactlySharp) {
  HeightGrid g(kGeom);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) g(r, c) = c < 20 ? 0.f : 0.3f;
  HeightGrid out;
  MedianFilter3x3().filter(g, out);
  expectEqualGrids(out, g);
}

TEST(MedianFilter3x3, KeepsACornerOfABox) {
  HeightGrid g(kGeom);
  g.data().setZero();
  g.data().block(10, 10, 10, 10).setConstant(0.2f);
  HeightGrid out;
  MedianFilter3x3().filter(g, out);
  // Interior and edges unchanged; only the box's corner cells (3 of 9 high) change.
  EXPECT_EQ(out(10, 10), 0.f);
  EXPECT_EQ(out(10, 11), 0.2f);
  EXPECT_EQ(out(15, 10), 0.2f);
  EXPECT_EQ(out(15, 15), 0.2f);
  EXPECT_EQ(out(9, 15), 0.f);
}

TEST(MedianFilter3x3, RemovesIsolatedSpikes) {
  HeightGrid g(kGeom);
  g.data().setConstant(0.1f);
  g(5, 5) = 2.f;
  g(20, 30) = -1.f;
  g(0, 0) = 3.f;   // corner: window of 4 cells
  g(0, 20) = 3.f;  // border
  HeightGrid out;
  MedianFilter3x3().filter(g, out);
  EXPECT_TRUE((out.data() == 0.1f).all());
}

TEST(MedianFilter3x3, UnknownCentreStaysUnknownAndHolesDoNotSpread) {
  HeightGrid g(kGeom);
  g.data().setConstant(0.5f);
  g(10, 10) = HeightGrid::kUnknown;
  g(10, 11) = HeightGrid::kUnknown;
  HeightGrid out;
  MedianFilter3x3().filter(g, out);
  EXPECT_TRUE(std::isnan(out(10, 10)));
  EXPECT_TRUE(std::isnan(out(10, 11)));
  EXPECT_EQ(out(10, 12), 0.5f);
  EXPECT_EQ(out.countKnown(), g.countKnown());
}

TEST(MedianFilter3x3, PartialWindowsTakeTheUpperMedianOfKnownCells) {
  HeightGrid g(GridGeometry(Position(0, 0), 1.f, 3, 3));
  g.data() << 1, 2, 3, 4, 5, 6, HeightGrid::kUnknown, 8, 9;
  HeightGrid out;
  MedianFilter3x3().filter(g, out);
  EXPECT_EQ(out(1, 1), 5.f);  // known: 1 2 3 4 5 6 8 9 -> upper median (index 4) is 5
  EXPECT_EQ(out(0, 0), 4.f);  // corner window: 1 2 4 5 -> 4
}

TEST(MedianFilter3x3, AgreesWithPclMedianFilterWhereAllCellsKnown) {
  const HeightGrid g = randomGrid(3, 0.f);
  HeightGrid out;
  MedianFilter3x3().filter(g, out);
  expectEqualGrids(out, pclMedian(g));
}

TEST(MedianFilter3x3, AgreesWithPclMedianFilterWithUnknownCells) {
  for (unsigned seed : {1u, 2u, 7u}) {
    const HeightGrid g = randomGrid(seed, 0.25f);
    HeightGrid out;
    MedianFilter3x3().filter(g, out);
    expectEqualGrids(out, pclMedian(g));
  }
}

// Both paths for windows with unknown cells: rows with few of them gather them one by
// one, rows with many (a far floor whose every other row is empty, as through a QVGA
// camera) go through the row pass.
TEST(MedianFilter3x3, AgreesWithPclMedianFilterOnStripedAndSparseGrids) {
  for (unsigned seed : {4u, 9u}) {
    HeightGrid g = randomGrid(seed, 0.01f);
    for (int r = 20; r < g.rows(); r += 2)
      for (int c = 0; c < g.cols(); ++c)
        if ((c + r / 2) % 7 != 0) g(r, c) = HeightGrid::kUnknown;
    HeightGrid out;
    MedianFilter3x3().filter(g, out);
    expectEqualGrids(out, pclMedian(g));
  }
}

TEST(MedianFilter3x3, InPlaceAndTinyGrids) {
  HeightGrid g = randomGrid(5, 0.1f);
  HeightGrid expected;
  MedianFilter3x3 mf;
  mf.filter(g, expected);
  mf.filter(g, g);
  expectEqualGrids(g, expected);
  for (int rows : {2, 3}) {  // PCL's filter needs height > 1 (organized)
    HeightGrid tiny(GridGeometry(Position(0, 0), 1.f, rows, 2), 1.f);
    tiny(0, 0) = 4.f;
    HeightGrid out;
    mf.filter(tiny, out);
    expectEqualGrids(out, pclMedian(tiny));
  }
  HeightGrid row(GridGeometry(Position(0, 0), 1.f, 1, 4));
  row.data() << 1.f, 9.f, 2.f, HeightGrid::kUnknown;
  HeightGrid out;
  mf.filter(row, out);
  EXPECT_EQ(out(0, 0), 9.f);  // {1, 9}: upper median
  EXPECT_EQ(out(0, 1), 2.f);  // {1, 9, 2}
  EXPECT_EQ(out(0, 2), 9.f);  // {9, 2}
  EXPECT_TRUE(std::isnan(out(0, 3)));
}

}  // namespace
