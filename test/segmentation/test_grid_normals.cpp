#include <predmap/common/error.h>
#include <predmap/filters/grid_cloud.h>
#include <predmap/segmentation/grid_normals.h>

#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace predmap;

namespace {

const GridGeometry kGeom(Position(-0.5f, 0.3f), 0.02f, 30, 40);

template <typename F>
HeightGrid surface(F f) {
  HeightGrid g(kGeom);
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const Position p = g.geometry().cellCentre(Index(r, c));
      g(r, c) = f(p.x(), p.y());
    }
  return g;
}

TEST(GridNormals, ExactOnPlanesOfKnownSlope) {
  for (const auto& [a, b] : {std::pair{0.f, 0.f}, {0.5f, 0.f}, {0.f, -0.3f}, {1.2f, 0.7f}}) {
    const HeightGrid g = surface([&](float x, float y) { return a * x + b * y + 0.25f; });
    NormalGrid n;
    GridNormals().compute(g, n);
    const Eigen::Vector3f expect = Eigen::Vector3f(-a, -b, 1.f).normalized();
    for (int r = 1; r < g.rows() - 1; ++r)
      for (int c = 1; c < g.cols() - 1; ++c) {
        ASSERT_NEAR(n.nx(r, c), expect.x(), 2e-4f) << a << " " << b;
        ASSERT_NEAR(n.ny(r, c), expect.y(), 2e-4f);
        ASSERT_NEAR(n.nz(r, c), expect.z(), 2e-4f);
      }
  }
}

TEST(GridNormals, BorderCellsHaveNoNormal) {
  const HeightGrid g = surface([](float, float) { return 0.f; });
  NormalGrid n;
  GridNormals().compute(g, n);
  for (int c = 0; c < g.cols(); ++c) {
    EXPECT_TRUE(std::isnan(n.nz(0, c)));
    EXPECT_TRUE(std::isnan(n.nx(g.rows() - 1, c)));
  }
  for (int r = 0; r < g.rows(); ++r) {
    EXPECT_TRUE(std::isnan(n.ny(r, 0)));
    EXPECT_TRUE(std::isnan(n.nz(r, g.cols() - 1)));
  }
  EXPECT_EQ(n.nz(1, 1), 1.f);
}

TEST(GridNormals, FullWindowsOnlyWhenAskedFor) {
  HeightGrid g = surface([](float x, float) { return 0.3f * x; });
  g(10, 10) = HeightGrid::kUnknown;
  NormalGrid n;
  GridNormals full;
  full.setMinKnown(9);
  full.compute(g, n);
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) {
      EXPECT_TRUE(std::isnan(n.nx(10 + dr, 10 + dc)));
      EXPECT_TRUE(std::isnan(n.ny(10 + dr, 10 + dc)));
      EXPECT_TRUE(std::isnan(n.nz(10 + dr, 10 + dc)));
    }
  EXPECT_FALSE(std::isnan(n.nz(10, 12)));
  EXPECT_FALSE(std::isnan(n.nz(8, 10)));
  EXPECT_THROW(full.setMinKnown(2), Error);
  EXPECT_THROW(full.setMinKnown(10), Error);
}

// Sparse far rays leave holes in windows: the known cells' plane still gives the normal,
// exactly for a plane; the unknown cell itself, and a window of too few or collinear known
// cells, have none.
TEST(GridNormals, PartialWindowsFitTheirKnownCells) {
  HeightGrid g(GridGeometry(Position(-0.5f, 0.3f), 0.02f, 50, 50));
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const Position p = g.geometry().cellCentre(Index(r, c));
      g(r, c) = 0.3f * p.x() - 0.2f * p.y() + 0.1f;
    }
  g(10, 10) = HeightGrid::kUnknown;
  for (int c = 20; c < 23; ++c)
    g(31, c) = g(29, c) = HeightGrid::kUnknown;  // cell (30, 21): one row known
  for (int r = 40; r < 43; ++r)
    for (int c = 40; c < 43; ++c)
      if ((r + c) % 2) g(r, c) = HeightGrid::kUnknown;  // cell (41, 41): 5 of 9, both axes
  NormalGrid n;
  GridNormals().compute(g, n);
  const Eigen::Vector3f expect = Eigen::Vector3f(-0.3f, 0.2f, 1.f).normalized();
  for (const auto& [r, c] : std::vector<std::pair<int, int>>{{9, 9}, {10, 11}, {11, 10}, {41, 41}})
    EXPECT_LT((Eigen::Vector3f(n.nx(r, c), n.ny(r, c), n.nz(r, c)) - expect).norm(), 1e-4f)
        << r << "," << c;
  EXPECT_TRUE(std::isnan(n.nz(10, 10))) << "an unknown cell has no normal";
  EXPECT_TRUE(std::isnan(n.nz(30, 21))) << "3 known cells are below min_known 5";
  GridNormals three;
  three.setMinKnown(3);
  three.compute(g, n);
  EXPECT_TRUE(std::isnan(n.nz(30, 21))) << "known cells on one line give no plane";
  GridNormals six;
  six.setMinKnown(6);
  six.compute(g, n);
  EXPECT_TRUE(std::isnan(n.nz(41, 41))) << "5 known cells are below min_known 6";
}

TEST(GridNormals, TinyGridsAreAllUnknown) {
  for (int rows : {1, 2})
    for (int cols : {1, 2, 5}) {
      HeightGrid g(GridGeometry(Position(0, 0), 0.1f, rows, cols), 0.f);
      NormalGrid n;
      GridNormals().compute(g, n);
      EXPECT_TRUE(n.nz.data().isNaN().all());
    }
}

// PCL's NormalEstimation (PCA of the neighbours within 1.5 cells, i.e. the 3x3 patch) on the
// organized form of a smooth curved surface: the two agree to a fraction of a degree.
TEST(GridNormals, AgreesWithPclNormalEstimation) {
  const HeightGrid g = surface(
      [](float x, float y) { return 0.1f * std::sin(3.f * x) + 0.05f * std::cos(4.f * y); });
  NormalGrid n;
  GridNormals().compute(g, n);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  toPointCloud(g, *cloud);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  ne.setRadiusSearch(1.5f * kGeom.resolution());
  ne.setViewPoint(0.f, 0.f, 10.f);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  double worst = 0.0;
  for (int r = 1; r < g.rows() - 1; ++r)
    for (int c = 1; c < g.cols() - 1; ++c) {
      const pcl::Normal& pn = normals.at(c, r);
      const Eigen::Vector3f a(n.nx(r, c), n.ny(r, c), n.nz(r, c));
      const Eigen::Vector3f b(pn.normal_x, pn.normal_y, pn.normal_z);
      worst = std::max(worst, std::acos(std::min(1.f, std::abs(a.dot(b)))) * 180.0 / M_PI);
    }
  EXPECT_LT(worst, 0.5);
}

}  // namespace
