#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>

#include "test_helpers.h"

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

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

namespace {

// A plane n.p + d = 0 in the sensor frame whose normal is tilted from `n` by `tilt` radians
// about the sensor's x axis.
Eigen::Vector4f tiltedPlane(const Eigen::Vector3f& n, float d, float tilt) {
  const Eigen::Vector3f t = Eigen::AngleAxisf(tilt, Eigen::Vector3f::UnitX()) * n;
  return Eigen::Vector4f(t.x(), t.y(), t.z(), d);
}

float angleBetween(const Eigen::Isometry3f& a, const Eigen::Isometry3f& b) {
  return Eigen::AngleAxisf(a.linear().transpose() * b.linear()).angle();
}

}  // namespace

// PCL writes the identity VIEWPOINT for any cloud without a pose: a camera's own organized
// cloud is told from one in a map frame by its points lying on their pixels' rays.
TEST(OpticalFrame, ACamerasOwnCloudGivesItsIntrinsics) {
  const sim::Scenario sc = sim::fig5Scenario();
  for (const sim::CameraIntrinsics& k : {sim::CameraIntrinsics(), sim::CameraIntrinsics::qvga()}) {
    // With a structured-light camera's noise, dropouts and millimetre depths: the noise is
    // along each pixel's ray.
    sim::DepthCamera camera(k);
    sim::DepthNoise noise;
    noise.sigma_const = 0.002f, noise.sigma_quadratic = 0.002f;
    noise.dropout = 0.05f, noise.quantization = 0.001f;
    camera.setNoise(noise);
    pcl::PointCloud<pcl::PointXYZ> cloud;
    camera.render(sc.scene, sc.camera_pose, cloud);
    const auto got = opticalFrameIntrinsics(cloud);
    ASSERT_TRUE(got) << k.width;
    EXPECT_NEAR(got->fx, k.fx, 0.01f * k.fx);
    EXPECT_NEAR(got->fy, k.fy, 0.01f * k.fy);
    EXPECT_NEAR(got->cx, k.cx, 0.5f);
    EXPECT_NEAR(got->cy, k.cy, 0.5f);
  }
}

TEST(OpticalFrame, AnyOtherFrameOrShapeIsNone) {
  const sim::Scenario sc = sim::fig5Scenario();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  sim::DepthCamera().render(sc.scene, sc.camera_pose, cloud);
  const auto moved = [&](const Eigen::Isometry3f& t) {
    pcl::PointCloud<pcl::PointXYZ> out = cloud;
    for (auto& p : out)
      if (std::isfinite(p.z)) p.getVector3fMap() = t * p.getVector3fMap();
    return out;
  };
  // The same points in the map frame, turned by 3 degrees, moved by 10 cm.
  EXPECT_FALSE(opticalFrameIntrinsics(moved(sc.camera_pose)));
  Eigen::Isometry3f turn = Eigen::Isometry3f::Identity();
  turn.rotate(Eigen::AngleAxisf(0.05f, Eigen::Vector3f::UnitY()));
  EXPECT_FALSE(opticalFrameIntrinsics(moved(turn)));
  Eigen::Isometry3f shift = Eigen::Isometry3f::Identity();
  shift.translation() = Eigen::Vector3f(0.1f, 0.f, 0.f);
  EXPECT_FALSE(opticalFrameIntrinsics(moved(shift)));
  // Not organized; too few points; a point behind the camera.
  pcl::PointCloud<pcl::PointXYZ> flat = cloud;
  flat.width = static_cast<std::uint32_t>(flat.size()), flat.height = 1;
  EXPECT_FALSE(opticalFrameIntrinsics(flat));
  pcl::PointCloud<pcl::PointXYZ> sparse(640, 480, pcl::PointXYZ(NAN, NAN, NAN));
  for (std::size_t i = 0; i < 50; ++i) sparse[i * 6000] = cloud[i * 6000];
  EXPECT_FALSE(opticalFrameIntrinsics(sparse));
  // The first column's points mirrored through the camera: on their rays' lines, but behind.
  pcl::PointCloud<pcl::PointXYZ> behind = cloud;
  for (std::uint32_t v = 0; v < behind.height; ++v) behind.at(0, v).getVector3fMap() *= -1.f;
  EXPECT_TRUE(opticalFrameIntrinsics(cloud));
  EXPECT_FALSE(opticalFrameIntrinsics(behind));
  EXPECT_FALSE(opticalFrameIntrinsics(pcl::PointCloud<pcl::PointXYZ>()));
  EXPECT_THROW(opticalFrameIntrinsics(cloud, 0.f), Error);
  EXPECT_THROW(opticalFrameIntrinsics(cloud, NAN), Error);
}

TEST(RealRecordings, EveryCameraCloudIsInItsOpticalFrame) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  // Kinect / Xtion clouds (fx = 525) and the textured stereo rig's (fx about 964).
  for (const std::string f :
       {"scenes/five_people.pcd", "scenes/milk_cartoon_all_small_clorox.pcd",
        "scenes/region_growing_rgb_tutorial.pcd", "scenes/table_scene_mug_stereo_textured.pcd",
        "mosd_learn/learn0.pcd", "mosd_learn/learn44.pcd",
        "pcl_grabber_sequence/frame_20121214T142255.814212.pcd"}) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    loadPcd(dir + "/" + f, cloud);
    const auto k = opticalFrameIntrinsics(cloud);
    ASSERT_TRUE(k) << f;
    EXPECT_NEAR(k->fx, k->fy, 0.5f) << f;
    EXPECT_TRUE(std::abs(k->fx - 525.f) < 1.f || std::abs(k->fx - 964.4f) < 1.f) << f << k->fx;
    EXPECT_NEAR(k->cx, 320.f, 1.f) << f;
  }
}

// A still camera whose per-frame floor estimates jitter by +-0.3 degrees and +-3 mm: one
// pose is held and converges to the mean; a tilt of 3 degrees or a 5 cm drop starts over.
TEST(LevelPoseSmoother, HoldsAStillCameraAndFollowsAMovedOne) {
  const Eigen::Vector3f n = Eigen::Vector3f(0.f, -0.7f, -0.7f).normalized();  // 45 deg down
  const float d = 1.2f;
  const Eigen::Isometry3f truth = levelPoseFromPlane(tiltedPlane(n, d, 0.f));
  LevelPoseSmoother smoother;
  float raw_error = 0.f, held_error = 0.f, held_step = 0.f;
  Eigen::Isometry3f last = Eigen::Isometry3f::Identity();
  for (int k = 0; k < 40; ++k) {
    LevelPose frame;
    const float jitter = (k % 2 ? 1.f : -1.f) * 0.0052f;  // 0.3 degrees
    frame.plane = tiltedPlane(n, d + (k % 3 - 1) * 0.003f, jitter);
    const Eigen::Isometry3f pose = smoother.update(frame);
    EXPECT_EQ(smoother.restarted(), k == 0) << k;
    if (k >= 10) {
      raw_error = std::max(raw_error, angleBetween(levelPoseFromPlane(frame.plane), truth));
      held_error = std::max(held_error, angleBetween(pose, truth));
      held_step = std::max(held_step, angleBetween(pose, last));
    }
    last = pose;
  }
  EXPECT_NEAR(raw_error, 0.0052f, 1e-4f);
  EXPECT_LT(held_error, raw_error / 5);  // a running mean over 10 frames of +-jitter
  EXPECT_LT(held_step, raw_error / 5);
  EXPECT_EQ(smoother.heldFrames(), 40);
  // The camera tilts down by 3 degrees: levelled anew on that frame, exactly.
  LevelPose tilted;
  tilted.plane = tiltedPlane(n, d, 0.052f);
  EXPECT_TRUE(smoother.update(tilted).isApprox(levelPoseFromPlane(tilted.plane), 1e-5f));
  EXPECT_TRUE(smoother.restarted());
  EXPECT_EQ(smoother.heldFrames(), 1);
  // ... and drops by 5 cm.
  LevelPose lower = tilted;
  lower.plane[3] = d - 0.05f;
  smoother.update(lower);
  EXPECT_TRUE(smoother.restarted());
  EXPECT_NEAR(smoother.plane()[3], d - 0.05f, 1e-5f);
}

TEST(LevelPoseSmoother, BadPlanesAndParametersAreErrors) {
  LevelPoseSmoother smoother;
  LevelPose frame;
  frame.plane = Eigen::Vector4f(0.f, -1.f, 0.f, 1.f);
  smoother.update(frame);
  const Eigen::Vector4f held = smoother.plane();
  for (const Eigen::Vector4f& bad :
       {Eigen::Vector4f(0.f, 0.f, 0.f, 1.f), Eigen::Vector4f(NAN, -1.f, 0.f, 1.f),
        Eigen::Vector4f(0.f, -1.f, 0.f, INFINITY)}) {
    frame.plane = bad;
    try {
      smoother.update(frame);
      ADD_FAILURE() << bad.transpose();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("plane"), std::string::npos) << e.what();
    }
    EXPECT_EQ(smoother.plane(), held) << "unchanged by a rejected frame";
  }
  LevelPoseSmoother::Parameters p;
  p.memory = 0;
  EXPECT_THROW(LevelPoseSmoother{p}, Error);
  p = {};
  p.max_tilt = NAN;
  EXPECT_THROW(LevelPoseSmoother{p}, Error);
  p = {};
  p.max_offset = -1.f;
  EXPECT_THROW(LevelPoseSmoother{p}, Error);
}
