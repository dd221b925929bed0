#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scene.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace predmap::sim;

namespace {

const Eigen::Vector3f kDown(0.f, 0.f, -1.f);

float hitFromAbove(const Primitive& p, float x, float y) {
  const float t = p.intersect(Eigen::Vector3f(x, y, 5.f), kDown, 0.f);
  return t < 0.f ? -1.f : 5.f - t;
}

TEST(Scene, PrimitivesAgainstAnalyticAnswers) {
  const Primitive box =
      Primitive::box({1.f, 2.f, 0.25f}, {0.4f, 0.2f, 0.5f}, static_cast<float>(M_PI / 2));
  // Yawed by 90 degrees: the 0.4 m side now runs along y.
  EXPECT_NEAR(hitFromAbove(box, 1.f, 2.19f), 0.5f, 1e-5f);
  EXPECT_LT(hitFromAbove(box, 1.15f, 2.f), 0.f);
  const Primitive ball = Primitive::sphere({0.f, 0.f, 0.3f}, 0.3f);
  EXPECT_NEAR(hitFromAbove(ball, 0.f, 0.f), 0.6f, 1e-5f);
  EXPECT_NEAR(hitFromAbove(ball, 0.18f, 0.f), 0.3f + std::sqrt(0.09f - 0.0324f), 1e-5f);
  const Primitive cyl = Primitive::cylinder({0.f, 0.f, 0.2f}, 0.1f, 0.4f);
  EXPECT_NEAR(hitFromAbove(cyl, 0.05f, 0.05f), 0.4f, 1e-5f);
  // Side wall, from the side.
  EXPECT_NEAR(cyl.intersect(Eigen::Vector3f(-1.f, 0.f, 0.1f), Eigen::Vector3f(1, 0, 0), 0.f), 0.9f,
              1e-5f);
  // A ramp 2 m long rising to 0.2 m along +x.
  const Primitive ramp = Primitive::ramp({0.f, 0.f}, {2.f, 1.f, 0.2f}, 0.f);
  EXPECT_NEAR(hitFromAbove(ramp, 0.5f, 0.f), 0.15f, 1e-5f);
  EXPECT_NEAR(hitFromAbove(ramp, -0.9f, 0.3f), 0.01f, 1e-5f);
  EXPECT_LT(hitFromAbove(ramp, 1.1f, 0.f), 0.f);
  Eigen::Vector2f g;
  EXPECT_NEAR(ramp.rampHeight({0.5f, 0.f}, &g), 0.15f, 1e-6f);
  EXPECT_NEAR(g.x(), 0.1f, 1e-6f);
}

// Projects a map point into the camera (pinhole), for pixel-level checks.
Eigen::Vector2f project(const Eigen::Isometry3f& T_map_cam, const CameraIntrinsics& k,
                        const Eigen::Vector3f& p) {
  const Eigen::Vector3f c = T_map_cam.inverse() * p;
  return Eigen::Vector2f(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
}

TEST(Scene, BoxCornerPixel) {
  Scene s;
  s.objects.push_back(Primitive::box({2.f, 0.f, 0.2f}, {0.4f, 0.4f, 0.4f}));
  const Eigen::Isometry3f pose =
      DepthCamera::headPose(0.f, 0.f, 1.65f, 0.f, static_cast<float>(M_PI / 4));
  DepthCamera cam;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::vector<int> ids;
  cam.render(s, pose, cloud, &ids);
  const CameraIntrinsics& k = cam.intrinsics();
  // The top face's far-left corner (+x, +y) and the face centre.
  const Eigen::Vector2f corner = project(pose, k, {2.2f, 0.2f, 0.4f});
  const Eigen::Vector2f centre = project(pose, k, {2.f, 0.f, 0.4f});
  const Eigen::Vector2f inward = (centre - corner).normalized();
  auto idAt = [&](const Eigen::Vector2f& px) {
    return ids[static_cast<int>(std::lround(px.y())) * k.width +
               static_cast<int>(std::lround(px.x()))];
  };
  EXPECT_EQ(idAt(corner + 2.f * inward), 1);  // just inside: the box
  EXPECT_EQ(idAt(corner - 2.f * inward), 0);  // just outside: the floor behind it
  // The depth at the face centre's pixel is the analytic depth of that point.
  const int u = static_cast<int>(std::lround(centre.x())),
            v = static_cast<int>(std::lround(centre.y()));
  const Eigen::Vector3f w = pose * cloud.at(u, v).getVector3fMap();
  EXPECT_NEAR(w.z(), 0.4f, 1e-4f);
  EXPECT_NEAR(w.x(), 2.f, 0.01f);
}

TEST(Scene, EveryPixelLiesOnThePrimitiveItShows) {
  Scene s;
  s.objects.push_back(Primitive::box({1.8f, -0.5f, 0.15f}, {0.4f, 0.3f, 0.3f}, 0.4f));
  s.objects.push_back(Primitive::sphere({2.5f, 0.4f, 0.2f}, 0.2f));
  s.objects.push_back(Primitive::cylinder({3.2f, -0.2f, 0.3f}, 0.15f, 0.6f));
  s.objects.push_back(Primitive::ramp({2.5f, -1.2f}, {1.f, 0.6f, 0.15f}, 0.2f));
  const Eigen::Isometry3f pose =
      DepthCamera::headPose(0.f, 0.f, 1.65f, 0.f, static_cast<float>(M_PI / 4));
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::vector<int> ids;
  DepthCamera().render(s, pose, cloud, &ids);
  int seen[5] = {};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (ids[i] < 0) continue;
    ++seen[ids[i]];
    const Eigen::Vector3f w = pose * cloud[i].getVector3fMap();
    if (ids[i] == 0) {
      ASSERT_NEAR(w.z(), 0.f, 1e-4f);
      continue;
    }
    Eigen::Vector3f lo, hi;
    s.objects[ids[i] - 1].bounds(lo, hi);
    ASSERT_TRUE((w.array() >= lo.array() - 1e-3f).all() && (w.array() <= hi.array() + 1e-3f).all())
        << "pixel " << i << " id " << ids[i];
  }
  for (int id = 0; id < 5; ++id) EXPECT_GT(seen[id], 100) << id;
}

}  // namespace
