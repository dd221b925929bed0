#include <predmap/common/error.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace predmap;
using namespace predmap::sim;

namespace {

TEST(TopView, TrueHeightsLabelsAndPlanarity) {
  Scene s;
  s.objects.push_back(Primitive::box({1.f, 1.f, 0.1f}, {0.4f, 0.4f, 0.2f}));
  s.objects.push_back(Primitive::sphere({2.f, 1.f, 0.2f}, 0.2f));
  const GridGeometry g(Position(0.f, 0.f), 0.1f, 20, 30);
  const TopView v = renderTopView(s, g);
  Index i;
  ASSERT_TRUE(g.index(Position(1.05f, 1.05f), i));
  EXPECT_NEAR(v.heights(i), 0.2f, 1e-5f);
  EXPECT_EQ(v.labels(i), 1u);
  EXPECT_EQ(v.planar(i), 1);
  ASSERT_TRUE(g.index(Position(2.05f, 1.05f), i));
  EXPECT_NEAR(v.heights(i), 0.2f + std::sqrt(0.04f - 2 * 0.0025f), 1e-5f);
  EXPECT_EQ(v.labels(i), 2u);
  EXPECT_EQ(v.planar(i), 0);
  ASSERT_TRUE(g.index(Position(0.25f, 0.25f), i));
  EXPECT_EQ(v.heights(i), 0.f);
  EXPECT_EQ(v.labels(i), 0u);
  EXPECT_EQ(v.heights.countKnown(), g.size());
}

TEST(TopView, HeightNoiseHasTheRequestedSpreadAndIsSeeded) {
  Scene s;
  const GridGeometry g(Position(0.f, 0.f), 0.1f, 100, 100);
  const TopView a = renderTopView(s, g, 0.01f, 3), b = renderTopView(s, g, 0.01f, 3);
  const TopView c = renderTopView(s, g, 0.01f, 4);
  EXPECT_TRUE((a.heights.data() == b.heights.data()).all());
  EXPECT_FALSE((a.heights.data() == c.heights.data()).all());
  const float sd = std::sqrt(a.heights.data().square().mean());
  EXPECT_NEAR(sd, 0.01f, 0.0005f);
  EXPECT_THROW(renderTopView(s, g, -0.1f), predmap::Error);
}

// The ground truth agrees with the rendered cloud: the highest projected point of each
// cell comes from the primitive that the label grid names there (all but border cells).
TEST(TopView, AgreesWithTheRenderedCloud) {
  const Scenario sc = fig5Scenario();
  const Scene scene = Simulation(sc.scene).sceneAt(1.0);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::vector<int> ids;
  DepthCamera().render(scene, sc.camera_pose, cloud, &ids);
  const TopView truth = renderTopView(scene, sc.grid);
  // Per cell, the id of the pixel whose map point is highest.
  HeightGrid top(sc.grid, -INFINITY);
  LabelGrid id_of(sc.grid, 0u);
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    if (ids[k] < 0) continue;
    const Eigen::Vector3f w = sc.camera_pose * cloud[k].getVector3fMap();
    Index i;
    if (!sc.grid.index(w.head<2>(), i) || w.z() <= top(i)) continue;
    top(i) = w.z();
    id_of(i) = static_cast<std::uint32_t>(ids[k]);
  }
  std::size_t cells = 0, agree = 0, object_cells = 0;
  for (int r = 0; r < sc.grid.rows(); ++r)
    for (int c = 0; c < sc.grid.cols(); ++c) {
      if (!std::isfinite(top(r, c))) continue;
      ++cells;
      agree += id_of(r, c) == truth.labels(r, c);
      object_cells += truth.labels(r, c) != 0;
    }
  ASSERT_GT(cells, 20000u);
  ASSERT_GT(object_cells, 500u);
  EXPECT_GT(static_cast<double>(agree) / cells, 0.99);
}

}  // namespace
