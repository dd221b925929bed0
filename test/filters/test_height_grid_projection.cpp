#include <predmap/common/error.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/sim/scenarios.h>

#include "test_helpers.h"

#include <pcl/common/transforms.h>
#include <pcl/filters/grid_minimum.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

using namespace predmap;
using predmap_test::makePoint;

namespace {

const GridGeometry kGrid(Position(0.f, 0.f), 1.f, 3, 4);  // x in [0,4), y in [0,3)

template <typename PointT>
class ProjectionTyped : public ::testing::Test {};
using XyzTypes = ::testing::Types<pcl::PointXYZ, pcl::PointXYZRGB, pcl::PointXYZRGBA,
                                  pcl::PointXYZL, pcl::PointXYZI, pcl::PointNormal>;
TYPED_TEST_SUITE(ProjectionTyped, XyzTypes);

TYPED_TEST(ProjectionTyped, HighestPointPerCell) {
  auto cloud = std::make_shared<pcl::PointCloud<TypeParam>>();
  cloud->push_back(makePoint<TypeParam>(0.5f, 0.5f, 1.f));
  cloud->push_back(makePoint<TypeParam>(0.7f, 0.2f, 3.f));
  cloud->push_back(makePoint<TypeParam>(0.1f, 0.9f, 2.f));
  cloud->push_back(makePoint<TypeParam>(3.9f, 2.9f, -1.f));
  HeightGridProjection<TypeParam> proj;
  proj.setInputCloud(cloud);
  proj.setGridGeometry(kGrid);
  HeightGrid grid;
  proj.filter(grid);
  EXPECT_EQ(grid.geometry(), kGrid);
  EXPECT_EQ(grid(0, 0), 3.f);
  EXPECT_EQ(grid(2, 3), -1.f);
  EXPECT_EQ(grid.countKnown(), 2u);
}

TEST(HeightGridProjection, AppliesTheSensorPose) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  // In the sensor frame: 1 m along the sensor's z axis.
  cloud->push_back(makePoint(0.f, 0.f, 1.f));
  // Sensor at (2, 1.5, 2) looking straight down (its z axis = map -z).
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.linear() =
      Eigen::AngleAxisf(static_cast<float>(M_PI), Eigen::Vector3f::UnitX()).toRotationMatrix();
  pose.translation() = Eigen::Vector3f(2.5f, 1.5f, 2.f);
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setGridGeometry(kGrid);
  proj.setSensorPose(pose);
  HeightGrid grid;
  proj.filter(grid);
  EXPECT_NEAR(grid(1, 2), 1.f, 1e-6f);
  EXPECT_EQ(grid.countKnown(), 1u);
}

TEST(HeightGridProjection, SkipsNonFiniteAndOutsidePoints) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->push_back(makePoint(0.5f, 0.5f, 1.f));
  cloud->push_back(makePoint(0.5f, 0.5f, nan));
  cloud->push_back(makePoint(0.5f, 0.5f, inf));  // would win the max if it got through
  cloud->push_back(makePoint(nan, 0.5f, 9.f));
  cloud->push_back(makePoint(-inf, 0.5f, 9.f));
  cloud->push_back(makePoint(0.5f, inf, 9.f));
  cloud->push_back(makePoint(4.f, 0.5f, 9.f));  // x == max edge: outside
  cloud->push_back(makePoint(-0.01f, 0.5f, 9.f));
  cloud->push_back(makePoint(0.5f, 3.5f, 9.f));
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setGridGeometry(kGrid);
  HeightGrid grid;
  proj.filter(grid);
  EXPECT_EQ(grid(0, 0), 1.f);
  EXPECT_EQ(grid.countKnown(), 1u);
}

TEST(HeightGridProjection, HeightBandDropsCeilingsAndBelowFloor) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->push_back(makePoint(0.5f, 0.5f, 2.5f));  // ceiling
  cloud->push_back(makePoint(0.5f, 0.5f, 0.3f));
  cloud->push_back(makePoint(1.5f, 0.5f, -0.5f));  // below floor
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setGridGeometry(kGrid);
  proj.setHeightBand(-0.1f, 2.f);
  HeightGrid grid;
  proj.filter(grid);
  EXPECT_EQ(grid(0, 0), 0.3f);
  EXPECT_TRUE(std::isnan(grid(0, 1)));
  EXPECT_THROW(proj.setHeightBand(1.f, 0.f), Error);
  EXPECT_THROW(proj.setHeightBand(std::nanf(""), 0.f), Error);
}

TEST(HeightGridProjection, HonoursIndices) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->push_back(makePoint(0.5f, 0.5f, 1.f));
  cloud->push_back(makePoint(0.5f, 0.5f, 5.f));
  cloud->push_back(makePoint(1.5f, 0.5f, 2.f));
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setIndices(std::make_shared<pcl::Indices>(pcl::Indices{0, 2}));
  proj.setGridGeometry(kGrid);
  HeightGrid grid;
  proj.filter(grid);
  EXPECT_EQ(grid(0, 0), 1.f);
  EXPECT_EQ(grid(0, 1), 2.f);
}

TEST(HeightGridProjection, EmptyAndAllNanCloudsGiveUnknownGrids) {
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setGridGeometry(kGrid);
  HeightGrid grid;
  proj.setInputCloud(std::make_shared<pcl::PointCloud<pcl::PointXYZ>>());
  proj.filter(grid);
  EXPECT_EQ(grid.size(), 12u);
  EXPECT_EQ(grid.countKnown(), 0u);
  auto nans = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(64, 48);
  for (auto& p : *nans) p.x = p.y = p.z = std::nanf("");
  proj.setInputCloud(nans);
  proj.filter(grid);
  EXPECT_EQ(grid.countKnown(), 0u);
}

TEST(HeightGridProjection, BadParametersThrow) {
  HeightGridProjection<pcl::PointXYZ> proj;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translation().x() = std::numeric_limits<float>::infinity();
  EXPECT_THROW(proj.setSensorPose(pose), Error);
  pose = Eigen::Isometry3f::Identity();
  pose.linear()(1, 1) = std::nanf("");
  EXPECT_THROW(proj.setSensorPose(pose), Error);
  HeightGrid grid;
  proj.setInputCloud(std::make_shared<pcl::PointCloud<pcl::PointXYZ>>());
  EXPECT_THROW(proj.filter(grid), Error);  // no geometry set
}

TEST(HeightGridProjection, OrganizedGridCloudOverload) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->push_back(makePoint(2.5f, 1.5f, 0.7f));
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setGridGeometry(kGrid);
  pcl::PointCloud<pcl::PointXYZ> grid_cloud;
  proj.filter(grid_cloud);
  ASSERT_EQ(grid_cloud.width, 4u);
  ASSERT_EQ(grid_cloud.height, 3u);
  EXPECT_FLOAT_EQ(grid_cloud.at(2, 1).z, 0.7f);
  EXPECT_FLOAT_EQ(grid_cloud.at(2, 1).x, 2.5f);
}

// Reference: what a PCL user would write. transformPointCloud, then GridMinimum on negated
// z gives the highest point per cell. GridMinimum's cells are aligned at multiples of the
// resolution, so the grid origin is chosen on that lattice.
TEST(HeightGridProjection, AgreesWithPclGridMinimumOnARenderedScene) {
  const sim::Scenario sc = sim::fig5Scenario();
  std::shared_ptr<pcl::PointCloud<pcl::PointXYZ>> cloud;
  HeightGrid ours = predmap_test::projectScenario(sc, cloud);

  pcl::PointCloud<pcl::PointXYZ> map_cloud;
  pcl::transformPointCloud(*cloud, map_cloud, sc.camera_pose.matrix());
  auto negated = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : map_cloud)
    if (pcl::isFinite(p)) negated->push_back(pcl::PointXYZ(p.x, p.y, -p.z));
  pcl::GridMinimum<pcl::PointXYZ> gm(sc.grid.resolution());
  gm.setInputCloud(negated);
  pcl::PointCloud<pcl::PointXYZ> lowest;
  gm.filter(lowest);
  HeightGrid ref(sc.grid);
  for (const auto& p : lowest) {
    Index i;
    // Classify by PCL's own lattice cell, from the cell's centre, so rounding differences
    // of points on cell borders cannot move a whole cell.
    const Position centre((std::floor(p.x / sc.grid.resolution()) + 0.5f) * sc.grid.resolution(),
                          (std::floor(p.y / sc.grid.resolution()) + 0.5f) * sc.grid.resolution());
    if (sc.grid.index(centre, i)) ref(i) = -p.z;
  }
  ASSERT_GT(ref.countKnown(), 20000u);
  std::size_t differ = 0;
  for (int r = 0; r < ours.rows(); ++r)
    for (int c = 0; c < ours.cols(); ++c) {
      const float a = ours(r, c), b = ref(r, c);
      if (std::isnan(a) != std::isnan(b) || (!std::isnan(a) && std::abs(a - b) > 1e-5f)) ++differ;
    }
  // Points within float rounding of a cell border may fall on either side in the two
  // computations; that can change only a handful of the 27 000 known cells.
  EXPECT_LT(differ, 60u) << "of " << ref.countKnown() << " known cells";
}

}  // namespace
