// The foundation stages on real recordings from ../shared/data/real (skipped when absent):
// projection against a brute-force reference, and the median filter against PCL's.
#include <predmap/filters/grid_cloud.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/segmentation/grid_normals.h>

#include "test_helpers.h"

#include <pcl/common/point_tests.h>
#include <pcl/filters/median_filter.h>
#include <pcl/io/pcd_io.h>

#include <gtest/gtest.h>

#include <map>

using namespace predmap;

namespace {

// Optical frame (z forward, y down) to a frame with x forward and z up, camera at 1 m: a
// rough but valid map frame for a hand-held camera looking ahead.
Eigen::Isometry3f opticalToLevel() {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Eigen::Vector3f(0, 0, 1.f);
  return T;
}

TEST(RealRecordings, ProjectionMatchesBruteForceOnGrabberFrames) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  // The sensor quantizes depth (map x here) to millimetres; an origin half a millimetre off
  // the centimetre lattice keeps quantized points off the cell borders, where float and
  // double rounding could put them on different sides.
  const GridGeometry geom(Position(0.0005f, -1.f), 0.01f, 200, 200);
  for (const char* name :
       {"frame_20121214T142255.814212.pcd", "frame_20121214T142256.332395.pcd"}) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>>();
    ASSERT_EQ(pcl::io::loadPCDFile(dir + "/pcl_grabber_sequence/" + name, *cloud), 0) << name;
    ASSERT_TRUE(cloud->isOrganized());
    HeightGridProjection<pcl::PointXYZRGBA> proj;
    proj.setInputCloud(cloud);
    proj.setSensorPose(opticalToLevel());
    proj.setGridGeometry(geom);
    HeightGrid grid;
    proj.filter(grid);

    // Brute force in double precision: per cell, the highest point.
    std::map<std::pair<int, int>, double> top;
    const Eigen::Matrix4d T = opticalToLevel().matrix().cast<double>();
    for (const auto& p : *cloud) {
      if (!pcl::isFinite(p)) continue;
      const Eigen::Vector4d w = T * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      const int c = static_cast<int>(std::floor((w.x() - 0.0005) / 0.01));
      const int r = static_cast<int>(std::floor((w.y() + 1.0) / 0.01));
      if (r < 0 || r >= 200 || c < 0 || c >= 200) continue;
      auto it = top.find({r, c});
      if (it == top.end() || w.z() > it->second) top[{r, c}] = w.z();
    }
    ASSERT_GT(top.size(), 4000u) << name;
    std::size_t agree = 0;
    for (const auto& [rc, z] : top)
      if (std::abs(grid(rc.first, rc.second) - z) < 1e-4) ++agree;
    // Float vs double rounding may move a point across a cell border; almost all agree.
    EXPECT_GT(agree, top.size() * 998 / 1000) << name;
    EXPECT_LE(grid.countKnown(), top.size() + top.size() / 500);
  }
}

TEST(RealRecordings, MedianAndNormalsOnARealGrid) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/scenes/milk_cartoon_all_small_clorox.pcd", *cloud), 0);
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setSensorPose(opticalToLevel());
  proj.setGridGeometry(GridGeometry(Position(0.f, -1.f), 0.01f, 200, 200));
  HeightGrid grid;
  proj.filter(grid);
  ASSERT_GT(grid.countKnown(), 5000u);

  HeightGrid ours;
  MedianFilter3x3().filter(grid, ours);
  auto organized = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  toPointCloud(grid, *organized);
  pcl::MedianFilter<pcl::PointXYZ> mf;
  mf.setInputCloud(organized);
  mf.setWindowSize(3);
  mf.setMaxAllowedMovement(std::numeric_limits<float>::max());
  pcl::PointCloud<pcl::PointXYZ> ref;
  mf.filter(ref);
  for (int r = 0; r < grid.rows(); ++r)
    for (int c = 0; c < grid.cols(); ++c) {
      const float z = ref.at(c, r).z;
      if (std::isnan(z))
        ASSERT_TRUE(std::isnan(ours(r, c)));
      else
        ASSERT_EQ(ours(r, c), z) << r << "," << c;
    }

  NormalGrid normals;
  GridNormals().compute(ours, normals);
  const auto valid = normals.nz.data().isFinite();
  ASSERT_GT(valid.count(), 1000);
  // Every normal that exists is unit length and points up.
  const Layer<float> len2 =
      normals.nx.data().square() + normals.ny.data().square() + normals.nz.data().square();
  EXPECT_TRUE((valid.select(len2, 1.f) - 1.f).abs().maxCoeff() < 1e-5f);
  EXPECT_TRUE((valid.select(normals.nz.data(), 1.f) > 0.f).all());
}

}  // namespace
