#include <predmap/common/error.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>

#include <gtest/gtest.h>

using namespace predmap;
using namespace predmap::sim;

namespace {

int movingCount(const Scenario& s) {
  int n = 0;
  for (const auto& o : s.scene.objects) n += o.motion.type != Motion::Type::Static;
  return n;
}

bool inView(const Scenario& s, const Eigen::Vector3f& p) {
  Index i;
  return s.grid.index(p.head<2>(), i);
}

TEST(Scenarios, Fig5HasThreeStaticAndThreeDynamicObjects) {
  const Scenario s = scenarioByName("fig5");
  EXPECT_EQ(s.grid.rows(), 200);
  EXPECT_EQ(s.grid.cols(), 200);
  EXPECT_FLOAT_EQ(s.grid.resolution(), 0.02f);
  EXPECT_EQ(s.scene.objects.size(), 6u);
  EXPECT_EQ(movingCount(s), 3);
}

TEST(Scenarios, GapBallStopsInTheGap) {
  const Scenario s = scenarioByName("gap");
  const Simulation sim(s.scene);
  const ObjectState ball = sim.state(s.scene.objects.size() - 1, s.duration);
  EXPECT_EQ(ball.velocity.norm(), 0.f);
  EXPECT_NEAR(ball.position.x(), 2.2f, 0.05f);
  EXPECT_NEAR(ball.position.y(), 0.f, 1e-4f);
}

TEST(Scenarios, OncomingBallComesTowardTheRobot) {
  const Scenario s = scenarioByName("oncoming");
  const Simulation sim(s.scene);
  const std::size_t ball = s.scene.objects.size() - 1;
  EXPECT_LT(sim.state(ball, 4.0).position.x(), sim.state(ball, 0.0).position.x() - 2.f);
  EXPECT_GT(sim.state(ball, 4.0).velocity.norm(), 0.4f);  // still rolling, nearly constant
}

TEST(Scenarios, CrossingBoxesEnterAndLeaveTheView) {
  const Scenario s = scenarioByName("crossing");
  const Simulation sim(s.scene);
  int entered = 0, left = 0;
  for (std::size_t i = 0; i < s.scene.objects.size(); ++i) {
    const bool start = inView(s, sim.state(i, 0.0).position);
    const bool end = inView(s, sim.state(i, s.duration).position);
    bool ever = false;
    for (const auto& st : sim.trajectory(i, 0.0, s.duration, 0.1)) ever |= inView(s, st.position);
    entered += !start && ever;
    left += ever && !end;
  }
  EXPECT_GE(entered, 2);
  EXPECT_GE(left, 1);
}

TEST(Scenarios, RandomIsDeterministicFromTheSeed) {
  const Scenario a = randomScenario(7), b = randomScenario(7), c = randomScenario(8);
  ASSERT_EQ(a.scene.objects.size(), b.scene.objects.size());
  for (std::size_t i = 0; i < a.scene.objects.size(); ++i) {
    EXPECT_EQ(a.scene.objects[i].position, b.scene.objects[i].position);
    EXPECT_EQ(a.scene.objects[i].motion.velocity, b.scene.objects[i].motion.velocity);
  }
  bool differs = a.scene.objects.size() != c.scene.objects.size();
  for (std::size_t i = 0; !differs && i < a.scene.objects.size(); ++i)
    differs = a.scene.objects[i].position != c.scene.objects[i].position;
  EXPECT_TRUE(differs);
  int moving = 0;
  for (std::uint32_t seed = 0; seed < 50; ++seed) moving += movingCount(randomScenario(seed));
  EXPECT_GT(moving, 40);
}

TEST(Scenarios, NoisyRenderingIsDeterministicFromTheSeed) {
  const Scenario s = scenarioByName("fig5");
  DepthNoise noise;
  noise.sigma_quadratic = 0.003f;
  noise.dropout = 0.05f;
  noise.seed = 11;
  DepthCamera cam(CameraIntrinsics::qvga());
  cam.setNoise(noise);
  pcl::PointCloud<pcl::PointXYZ> a, b;
  cam.render(s.scene, s.camera_pose, a);
  cam.render(s.scene, s.camera_pose, b);
  ASSERT_EQ(a.size(), 320u * 240u);
  std::size_t nan = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i].z)) {
      ASSERT_TRUE(std::isnan(b[i].z));
      ++nan;
    } else {
      ASSERT_EQ(a[i].z, b[i].z);
    }
  }
  EXPECT_GT(nan, a.size() / 40);  // dropout and shadows
}

// A survey for the global map: the static objects only, and a camera that circles the grid's
// centre once at the scenario camera's height, pitch and distance, always looking at it.
TEST(Scenarios, SurveyCirclesTheGridAndSeesTheStaticSceneOnly) {
  const Scenario s = fig5Scenario();
  const Scene still = surveyScene(s);
  ASSERT_EQ(still.objects.size(), 3u);
  for (const auto& o : still.objects) EXPECT_EQ(o.motion.type, Motion::Type::Static);
  const Eigen::Vector3f centre(2.5f, 0.f, 0.f);  // of the 4 m grid from (0.5, -2)
  const Eigen::Isometry3f start = s.cameraPoseAt(0.0);
  EXPECT_TRUE(surveyPoseAt(s, 0.0).isApprox(start, 1e-5f));
  EXPECT_TRUE(surveyPoseAt(s, 1.0).isApprox(start, 1e-4f));
  const auto ahead = [](const Eigen::Isometry3f& pose) {  // the optical axis, level
    Eigen::Vector3f z = pose.linear().col(2);
    z.z() = 0.f;
    return z.normalized();
  };
  const float radius = (start.translation() - centre).head<2>().norm();
  for (const double turn : {0.125, 0.25, 0.5, 0.8}) {
    const Eigen::Isometry3f pose = surveyPoseAt(s, turn);
    const Eigen::Vector3f to_centre = centre - pose.translation();
    EXPECT_NEAR(pose.translation().z(), start.translation().z(), 1e-5f) << turn;
    EXPECT_NEAR(to_centre.head<2>().norm(), radius, 1e-4f) << turn;
    EXPECT_GT(ahead(pose).dot(Eigen::Vector3f(to_centre.x(), to_centre.y(), 0.f).normalized()),
              0.9999f)
        << turn;
    EXPECT_NEAR(pose.linear().col(2).z(), start.linear().col(2).z(), 1e-5f) << "pitch " << turn;
  }
  // Half a turn: on the far side of the centre, looking back along -x.
  EXPECT_NEAR(surveyPoseAt(s, 0.5).translation().x(), 2.f * centre.x(), 1e-4f);
  EXPECT_NEAR(ahead(surveyPoseAt(s, 0.5)).x(), -1.f, 1e-4f);
}

TEST(Scenarios, UnknownNameIsAnError) {
  try {
    scenarioByName("nope");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'nope'"), std::string::npos);
  }
  for (const auto& n : scenarioNames()) EXPECT_NO_THROW(scenarioByName(n));
}

}  // namespace
