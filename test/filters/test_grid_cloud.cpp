#include <predmap/common/error.h>
#include <predmap/filters/grid_cloud.h>
#include <predmap/io/grid_pcd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace predmap;

namespace {

HeightGrid sampleGrid() {
  HeightGrid h(GridGeometry(Position(-1.f, 2.f), 0.05f, 3, 4));
  h(0, 0) = 0.1f;
  h(1, 2) = -0.25f;
  h(2, 3) = 1.5f;
  return h;
}

void expectSameGrid(const HeightGrid& a, const HeightGrid& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_NEAR(a.geometry().resolution(), b.geometry().resolution(), 1e-6f);
  EXPECT_NEAR(a.geometry().origin().x(), b.geometry().origin().x(), 1e-5f);
  EXPECT_NEAR(a.geometry().origin().y(), b.geometry().origin().y(), 1e-5f);
  for (int r = 0; r < a.rows(); ++r)
    for (int c = 0; c < a.cols(); ++c) {
      if (std::isnan(a(r, c)))
        EXPECT_TRUE(std::isnan(b(r, c))) << r << "," << c;
      else
        EXPECT_EQ(a(r, c), b(r, c)) << r << "," << c;
    }
}

TEST(GridCloud, OrganizedLayoutWithCellCentres) {
  const HeightGrid h = sampleGrid();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  toPointCloud(h, cloud);
  EXPECT_EQ(cloud.width, 4u);
  EXPECT_EQ(cloud.height, 3u);
  EXPECT_FALSE(cloud.is_dense);
  EXPECT_FLOAT_EQ(cloud.at(2, 1).x, -1.f + 2.5f * 0.05f);
  EXPECT_FLOAT_EQ(cloud.at(2, 1).y, 2.f + 1.5f * 0.05f);
  EXPECT_FLOAT_EQ(cloud.at(2, 1).z, -0.25f);
  EXPECT_TRUE(std::isnan(cloud.at(1, 1).z));
}

TEST(GridCloud, RoundTripInfersGeometry) {
  const HeightGrid h = sampleGrid();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  toPointCloud(h, cloud);
  expectSameGrid(h, fromPointCloud(cloud));
  expectSameGrid(h, fromPointCloud(cloud, h.geometry()));
}

TEST(GridCloud, RejectsCloudsThatAreNotGrids) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  toPointCloud(sampleGrid(), cloud);
  pcl::PointCloud<pcl::PointXYZ> moved = cloud;
  moved.at(3, 2).x += 0.02f;
  EXPECT_THROW(fromPointCloud(moved), Error);
  pcl::PointCloud<pcl::PointXYZ> flat = cloud;
  flat.width = static_cast<std::uint32_t>(flat.size());
  flat.height = 1;
  EXPECT_THROW(fromPointCloud(flat), Error);  // x spacing wraps at the old row end
  pcl::PointCloud<pcl::PointXYZ> unorganized;
  unorganized.push_back(pcl::PointXYZ(0, 0, 0));
  unorganized.push_back(pcl::PointXYZ(1, 0, 0));
  unorganized.height = 1;
  unorganized.width = 2;
  EXPECT_NO_THROW(fromPointCloud(unorganized));  // a 1 x 2 grid is fine
  pcl::PointCloud<pcl::PointXYZ> single;
  single.push_back(pcl::PointXYZ(0, 0, 0));
  EXPECT_THROW(fromPointCloud(single), Error);
  EXPECT_THROW(fromPointCloud(cloud, GridGeometry(Position(0, 0), 0.05f, 4, 3)), Error);
}

TEST(GridCloud, PcdSaveAndLoad) {
  const auto dir = std::filesystem::temp_directory_path() / "predmap_test_grid_cloud";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "grid.pcd").string();
  const HeightGrid h = sampleGrid();
  saveGridPCD(path, h);
  expectSameGrid(h, loadGridPCD(path));
}

TEST(GridCloud, MissingOrCorruptFilesNameThePath) {
  const auto dir = std::filesystem::temp_directory_path() / "predmap_test_grid_cloud";
  std::filesystem::create_directories(dir);
  const std::string missing = (dir / "does_not_exist.pcd").string();
  try {
    loadGridPCD(missing);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
  const std::string corrupt = (dir / "corrupt.pcd").string();
  std::ofstream(corrupt) << "# .PCD v0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                            "WIDTH 10\nHEIGHT 10\nPOINTS 100\nDATA binary\n\x01\x02";
  EXPECT_THROW(loadGridPCD(corrupt), Error);
  EXPECT_THROW(saveGridPCD("/nonexistent_dir/x/grid.pcd", sampleGrid()), Error);
}

}  // namespace
