#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace predmap;

namespace {

std::string tempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "predmap_test_pcd_file";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

void expectErrorNamingPath(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  try {
    loadPcd(path, cloud);
    FAIL() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(PcdFile, RoundTripKeepsPointsAndViewpoint) {
  pcl::PointCloud<pcl::PointXYZ> cloud(3, 2);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    cloud[i] = pcl::PointXYZ(i, 2.f * i, std::nanf(""));
  cloud.sensor_origin_ = Eigen::Vector4f(1, 2, 3, 0);
  cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(0.5f, Eigen::Vector3f::UnitY()));
  const std::string path = tempPath("roundtrip.pcd");
  savePcd(path, cloud);
  pcl::PointCloud<pcl::PointXYZ> back;
  loadPcd(path, back);
  ASSERT_EQ(back.width, 3u);
  ASSERT_EQ(back.height, 2u);
  EXPECT_EQ(back[5].y, 10.f);
  EXPECT_TRUE(std::isnan(back[5].z));
  EXPECT_TRUE(back.sensor_origin_.isApprox(cloud.sensor_origin_));
  EXPECT_TRUE(back.sensor_orientation_.isApprox(cloud.sensor_orientation_));
}

// PCL's default VIEWPOINT and the OpenNI grabber's display orientation (origin 0, a half
// turn about x, either sign of the quaternion) are no pose; a pose that only turns, or the
// half turn away from the origin, is one.
TEST(PcdFile, IdentityAndOpenniDisplayViewpointsAreNoPose) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  EXPECT_FALSE(hasViewpoint(cloud));
  EXPECT_FALSE(hasDisplayViewpoint(cloud));
  for (const float x : {1.f, -1.f}) {
    cloud.sensor_orientation_ = Eigen::Quaternionf(0.f, x, 0.f, 0.f);  // w, x, y, z
    EXPECT_TRUE(hasDisplayViewpoint(cloud));
    EXPECT_FALSE(hasViewpoint(cloud));
  }
  cloud.sensor_origin_ = Eigen::Vector4f(0.f, 0.f, 1.2f, 0.f);
  EXPECT_FALSE(hasDisplayViewpoint(cloud));
  EXPECT_TRUE(hasViewpoint(cloud));
  cloud.sensor_origin_.setZero();
  cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(3.f, Eigen::Vector3f::UnitX()));
  EXPECT_FALSE(hasDisplayViewpoint(cloud));
  EXPECT_TRUE(hasViewpoint(cloud));
  cloud.sensor_orientation_ = Eigen::Quaternionf(0.f, 0.f, 1.f, 0.f);  // a half turn about y
  EXPECT_TRUE(hasViewpoint(cloud));
}

TEST(PcdFile, BadFilesAreErrorsNotCrashes) {
  expectErrorNamingPath(tempPath("missing.pcd"));
  const std::string text = tempPath("text.pcd");
  std::ofstream(text) << "not a pcd file\n";  // crashes pcl::io::loadPCDFile
  expectErrorNamingPath(text);
  const std::string empty = tempPath("empty.pcd");
  std::ofstream(empty).flush();
  expectErrorNamingPath(empty);
  const std::string truncated = tempPath("truncated.pcd");
  std::ofstream(truncated) << "# .PCD v0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                              "WIDTH 10\nHEIGHT 10\nPOINTS 100\nDATA binary\n\x01\x02";
  expectErrorNamingPath(truncated);
  const std::string no_xyz = tempPath("no_xyz.pcd");
  std::ofstream(no_xyz) << "# .PCD v0.7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\n"
                           "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1\n2\n";
  expectErrorNamingPath(no_xyz);
  const std::string dir = std::filesystem::temp_directory_path().string();
  expectErrorNamingPath(dir);
}

TEST(PcdFile, UnwritablePathIsAnError) {
  pcl::PointCloud<pcl::PointXYZ> cloud(1, 1);
  EXPECT_THROW(savePcd("/nonexistent_dir/x/cloud.pcd", cloud), Error);
}

}  // namespace
