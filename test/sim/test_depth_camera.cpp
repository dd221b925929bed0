#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace predmap::sim;

namespace {

TEST(DepthCamera, RangeToTheFloorFromAKnownPose) {
  Scene floor_only;
  const float pitch = static_cast<float>(M_PI / 4.0);
  const Eigen::Isometry3f pose = DepthCamera::headPose(0.f, 0.f, 1.65f, 0.f, pitch);
  DepthCamera cam;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::vector<int> ids;
  cam.render(floor_only, pose, cloud, &ids);
  ASSERT_EQ(cloud.width, 640u);
  ASSERT_EQ(cloud.height, 480u);
  // The principal point looks along the optical axis: depth = height / sin(pitch). The
  // principal point is at (319.5, 239.5); pixel (320, 240) is half a pixel off, so compare
  // through the map frame instead: every floor point must land at z = 0.
  const pcl::PointXYZ& p = cloud.at(320, 240);
  ASSERT_TRUE(std::isfinite(p.z));
  EXPECT_NEAR(p.z, 1.65f / std::sin(pitch), 0.01f);
  for (const auto& q : cloud) {
    if (!std::isfinite(q.z)) continue;
    const Eigen::Vector3f w = pose * q.getVector3fMap();
    ASSERT_NEAR(w.z(), 0.f, 1e-4f);
    ASSERT_GE(q.z, 0.5f);
    ASSERT_LE(q.z, 4.5f);
  }
  EXPECT_EQ(ids[240 * 640 + 320], 0);
}

TEST(DepthCamera, TallBoxCastsAShadow) {
  Scene s;
  s.objects.push_back(Primitive::box({2.f, 0.f, 0.5f}, {0.3f, 0.3f, 1.f}));
  const Eigen::Isometry3f pose = defaultHeadPose();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::vector<int> ids;
  DepthCamera().render(s, pose, cloud, &ids);
  // A floor point just behind the box (x = 2.4, y = 0) is hidden: no pixel sees it.
  bool box_seen = false, floor_behind_seen = false;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (ids[i] == 1) box_seen = true;
    if (ids[i] != 0) continue;
    const Eigen::Vector3f w = pose * cloud[i].getVector3fMap();
    if (w.x() > 2.2f && w.x() < 2.6f && std::abs(w.y()) < 0.05f) floor_behind_seen = true;
  }
  EXPECT_TRUE(box_seen);
  EXPECT_FALSE(floor_behind_seen);
}

}  // namespace
