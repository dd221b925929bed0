// HeightGridProjection::setDepthSmoothing: an organized cloud's inverse depth averaged over
// each pixel's like neighbours before the projection.
#include <predmap/common/error.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/filters/impl/height_grid_projection.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <vector>

using namespace predmap;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// fig5's head camera (1.65 m up, 45 degrees down) over a bare floor and one box whose front
// face stands 3.45 m ahead (about 3.8 m from the camera: depth noise 2.6 cm at 0.002 z^2).
sim::Scenario farBox() {
  sim::Scenario sc = sim::fig5Scenario();
  sc.scene.objects = {sim::Primitive::box(Eigen::Vector3f(3.6f, 0.f, 0.125f),
                                          Eigen::Vector3f(0.3f, 0.3f, 0.25f), 0.f)};
  return sc;
}

std::shared_ptr<Cloud> render(const sim::Scenario& sc, float noise, std::uint32_t seed = 7) {
  sim::DepthCamera camera;
  sim::DepthNoise n;
  n.sigma_quadratic = noise;
  n.seed = seed;
  camera.setNoise(n);
  auto cloud = std::make_shared<Cloud>();
  camera.render(sc.scene, sc.camera_pose, *cloud);
  return cloud;
}

HeightGrid project(const sim::Scenario& sc, const std::shared_ptr<Cloud>& cloud, float smoothing) {
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setSensorPose(sc.camera_pose);
  proj.setGridGeometry(sc.grid);
  proj.setDepthSmoothing(smoothing);
  HeightGrid grid;
  proj.filter(grid);
  return grid;
}

float at(const HeightGrid& g, std::size_t i) { return g.data().data()[i]; }
bool same(float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// Cells of the box's width (|y| < 0.13) between from_x and to_x that stand above 5 cm.
int raisedCells(const HeightGrid& g, float from_x, float to_x) {
  int n = 0;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const Position p = g.geometry().cellCentre(Index(r, c));
      if (p.x() >= from_x && p.x() < to_x && std::abs(p.y()) < 0.13f && g(r, c) > 0.05f) ++n;
    }
  return n;
}

// The standard deviation of the known floor cells' heights between from_x and to_x, off
// the box's side.
double floorSpread(const HeightGrid& g, float from_x, float to_x) {
  double s = 0.0, ss = 0.0;
  int n = 0;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const Position p = g.geometry().cellCentre(Index(r, c));
      if (p.x() < from_x || p.x() >= to_x || std::abs(p.y()) < 0.6f || !std::isfinite(g(r, c)))
        continue;
      s += g(r, c), ss += double(g(r, c)) * g(r, c), ++n;
    }
  return n > 1 ? std::sqrt(std::max(0.0, ss / n - (s / n) * (s / n))) : NAN;
}

TEST(DepthSmoothing, AFarFaceNoLongerSmearsOverTheFloorInFrontOfIt) {
  const sim::Scenario sc = farBox();
  const auto cloud = render(sc, 0.002f);
  const HeightGrid raw = project(sc, cloud, 0.f), smoothed = project(sc, cloud, 0.0025f);
  // In front of the face (3.25-3.43 m), the highest point per cell is the face's, pushed
  // toward the camera by the noise along its ray.
  const int smear_raw = raisedCells(raw, 3.25f, 3.43f), smear = raisedCells(smoothed, 3.25f, 3.43f);
  EXPECT_GT(smear_raw, 30);
  EXPECT_LT(2 * smear, smear_raw) << smear << " smeared cells against " << smear_raw;
  std::cout << "smeared " << smear_raw << " -> " << smear << ", top "
            << raisedCells(raw, 3.47f, 3.73f) << " -> " << raisedCells(smoothed, 3.47f, 3.73f)
            << ", spread " << floorSpread(raw, 3.2f, 4.2f) << " -> "
            << floorSpread(smoothed, 3.2f, 4.2f) << "\n";
  // The box itself stays: its top is still seen whole where it is.
  EXPECT_GT(raisedCells(smoothed, 3.47f, 3.73f), 120);
  // The far floor is flatter.
  const double spread_raw = floorSpread(raw, 3.2f, 4.2f),
               spread = floorSpread(smoothed, 3.2f, 4.2f);
  EXPECT_LT(2.0 * spread, spread_raw) << spread << " m against " << spread_raw << " m";
}

TEST(DepthSmoothing, KeepsANoiseFreeSceneWhereItIs) {
  // On a plane, a pixel's neighbours' depths lie almost symmetrically around its own (the
  // depth's curvature over a pixel is tiny: 0.03 mm at 4 m on fig5's floor), so their mean
  // is its depth: the floor and the faces of fig5's boxes stay where they are. Along the
  // objects' rims, where a neighbour lies across a crease or a small depth jump, a cell may
  // change.
  const sim::Scenario sc = sim::fig5Scenario();
  const auto cloud = render(sc, 0.f);
  const HeightGrid raw = project(sc, cloud, 0.f), smoothed = project(sc, cloud, 0.0025f);
  std::size_t both = 0, moved = 0, only_one = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const bool a = std::isfinite(at(raw, i)), b = std::isfinite(at(smoothed, i));
    if (a != b) ++only_one;
    if (!a || !b) continue;
    ++both;
    moved += std::abs(at(raw, i) - at(smoothed, i)) > 0.005f;
  }
  ASSERT_GT(both, 20000u);
  EXPECT_LT(moved, both / 200) << moved << " of " << both;
  EXPECT_LT(only_one, both / 200) << only_one << " of " << both;
}

TEST(DepthSmoothing, NeverAveragesAcrossADepthJump) {
  // Three rows at 2 m (u < 8) and 4 m (u >= 8) with 1-2% of noise: a neighbour on the other
  // side lies far beyond the tolerance (3 sqrt(2) 0.0025 z^2: 4 cm at 2 m), so each pixel's
  // smoothed depth stays on its own side and within its own side's noise.
  const int n = 16;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float tolerance = 3.f * std::sqrt(2.f) * 0.0025f;
  std::vector<float> rows[3];
  const float noise[3][4] = {{0.01f, -0.005f, 0.f, 0.0075f},
                             {-0.01f, 0.005f, 0.0025f, -0.0075f},
                             {0.005f, 0.f, -0.01f, 0.01f}};
  for (int k = 0; k < 3; ++k) {
    rows[k].assign(n + 2, nan);
    for (int u = 0; u < n; ++u) rows[k][u + 1] = (u < 8 ? 2.f : 4.f) * (1.f + noise[k][u % 4]);
  }
  rows[1][1 + 5] = nan;   // a missing pixel
  rows[0][1 + 12] = nan;  // and a missing neighbour
  std::vector<float> scale(n);
  detail::smoothDepthRow(rows[0].data() + 1, rows[1].data() + 1, rows[2].data() + 1, n, tolerance,
                         scale.data());
  for (int u = 0; u < n; ++u) {
    const float z = rows[1][u + 1];
    if (std::isnan(z)) {
      EXPECT_TRUE(std::isnan(scale[u])) << "pixel " << u;
      continue;
    }
    const float smoothed = scale[u] * z;
    if (u < 8)
      EXPECT_NEAR(smoothed, 2.f, 0.02f) << "pixel " << u;
    else
      EXPECT_NEAR(smoothed, 4.f, 0.04f) << "pixel " << u;
  }
  // A pixel whose neighbours are all missing keeps its depth.
  std::vector<float> lone(n + 2, nan);
  lone[1 + 3] = 2.5f;
  detail::smoothDepthRow(lone.data() + 1, lone.data() + 1, lone.data() + 1, n, tolerance,
                         scale.data());
  EXPECT_EQ(scale[3], 1.f);
}

TEST(DepthSmoothing, OnlyOrganizedCloudsWithoutIndices) {
  const sim::Scenario sc = farBox();
  auto cloud = render(sc, 0.002f);
  const HeightGrid raw = project(sc, cloud, 0.f);
  // The same points as one row (unorganized): projected as they are.
  auto flat = std::make_shared<Cloud>(*cloud);
  flat->width = static_cast<std::uint32_t>(flat->size()), flat->height = 1;
  const HeightGrid flat_grid = project(sc, flat, 0.0025f);
  for (std::size_t i = 0; i < raw.size(); ++i) ASSERT_TRUE(same(at(raw, i), at(flat_grid, i)));
  // With indices (every point): as they are too.
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  auto all = std::make_shared<pcl::Indices>(cloud->size());
  for (std::size_t i = 0; i < all->size(); ++i) (*all)[i] = static_cast<int>(i);
  proj.setIndices(all);
  proj.setSensorPose(sc.camera_pose);
  proj.setGridGeometry(sc.grid);
  proj.setDepthSmoothing(0.0025f);
  HeightGrid indexed;
  proj.filter(indexed);
  for (std::size_t i = 0; i < raw.size(); ++i) ASSERT_TRUE(same(at(raw, i), at(indexed, i)));
}

TEST(DepthSmoothing, BadNoiseThrows) {
  HeightGridProjection<pcl::PointXYZ> proj;
  EXPECT_THROW(proj.setDepthSmoothing(-0.001f), Error);
  EXPECT_THROW(proj.setDepthSmoothing(std::nanf("")), Error);
  EXPECT_THROW(proj.setDepthSmoothing(std::numeric_limits<float>::infinity()), Error);
  proj.setDepthSmoothing(0.f);
  EXPECT_EQ(proj.getDepthSmoothing(), 0.f);
}

}  // namespace
