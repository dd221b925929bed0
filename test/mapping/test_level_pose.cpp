#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/sim/scenarios.h>

#include "test_helpers.h"

#include <pcl/point_types.h>

#include <gtest/gtest.h>

using namespace predmap;

namespace {

TEST(LevelPose, RecoversTheHeadPoseFromTheFloor) {
  const sim::Scenario sc = sim::fig5Scenario();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  sim::DepthCamera().render(sc.scene, sc.camera_pose, cloud);
  const LevelPose lp = estimateLevelPose(cloud);
  // The camera looks along map +x with no roll: the levelled frame is the scenario's.
  EXPECT_TRUE(lp.pose.matrix().isApprox(sc.camera_pose.matrix(), 1e-3f)) << lp.pose.matrix();
  EXPECT_NEAR(lp.pose.translation().z(), 1.65f, 2e-3f);
  EXPECT_GT(lp.inliers, cloud.size() / 2);
  EXPECT_GT(lp.plane[3], 0.f);
}

TEST(LevelPose, TooFewPointsOrNoPlaneIsAnError) {
  pcl::PointCloud<pcl::PointXYZ> empty;
  EXPECT_THROW(estimateLevelPose(empty), Error);
  pcl::PointCloud<pcl::PointXYZ> nans(10, 10, pcl::PointXYZ(NAN, NAN, NAN));
  try {
    estimateLevelPose(nans);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("finite points = 0"), std::string::npos) << e.what();
  }
  // Points scattered in a volume: no plane holds 90% of them.
  pcl::PointCloud<pcl::PointXYZ> blob;
  for (int i = 0; i < 1000; ++i)
    blob.push_back(pcl::PointXYZ(std::sin(i * 1.3f), std::cos(i * 2.1f), 2.f + std::sin(i * 0.7f)));
  EXPECT_THROW(estimateLevelPose(blob, 0.01f, 0.9f), Error);
}

TEST(RealRecordings, LevelsTheGrabberFramesOnTheCarpet) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  pcl::PointCloud<pcl::PointXYZRGBA> cloud;
  loadPcd(dir + "/pcl_grabber_sequence/frame_20121214T142255.814212.pcd", cloud);
  const LevelPose lp = estimateLevelPose(cloud);
  EXPECT_GT(lp.inliers, 50000u);
  // A hand-held camera: somewhere between 0.3 and 2 m above the floor.
  EXPECT_GT(lp.pose.translation().z(), 0.3f);
  EXPECT_LT(lp.pose.translation().z(), 2.f);
  // The floor's inliers land at z = 0 in the levelled frame.
  std::size_t near = 0, finite = 0;
  for (const auto& p : cloud) {
    if (!std::isfinite(p.z)) continue;
    ++finite;
    near += std::abs((lp.pose * p.getVector3fMap()).z()) < 0.02f;
  }
  EXPECT_GE(near, lp.inliers * 95 / 100);
}

}  // namespace
