#pragma once
// Shared helpers for the test suite: the real-data folder and small cloud builders.

#include <predmap/filters/height_grid_projection.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace predmap_test {

/// The folder of real recordings (../shared/data/real), from PREDMAP_REAL_DATA; empty if
/// unset or absent, in which case tests GTEST_SKIP() with a message.
inline std::string realDataDir() {
  const char* env = std::getenv("PREDMAP_REAL_DATA");
  if (!env || !*env || !std::filesystem::is_directory(env)) return {};
  return env;
}

/// True in the ASan + UBSan build (PREDMAP_SANITIZED), where code runs ~10 times slower: the
/// long statistical tests check fewer scenes there (memory errors show on any scene; the
/// Release run checks the full set).
#ifdef PREDMAP_SANITIZED
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

#define PREDMAP_REQUIRE_REAL_DATA(dir)                                                 \
  const std::string dir = predmap_test::realDataDir();                                 \
  if (dir.empty())                                                                     \
  GTEST_SKIP() << "PREDMAP_REAL_DATA is unset or not a directory; skipping real-data " \
                  "test (scripts/test sets it to ../shared/data/real when present)"

template <typename PointT = pcl::PointXYZ>
PointT makePoint(float x, float y, float z) {
  PointT p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

/// Renders the scenario's scene with the default depth camera into cloud and projects it
/// into the scenario's grid.
inline predmap::HeightGrid projectScenario(const predmap::sim::Scenario& sc,
                                           std::shared_ptr<pcl::PointCloud<pcl::PointXYZ>>& cloud) {
  cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  predmap::sim::DepthCamera().render(sc.scene, sc.camera_pose, *cloud);
  predmap::HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setSensorPose(sc.camera_pose);
  proj.setGridGeometry(sc.grid);
  predmap::HeightGrid grid;
  proj.filter(grid);
  return grid;
}

/// Runs the scenario's first `frames` frames at fps through the simulated head camera
/// (640x480; depth noise sigma = noise z^2, a new seed per frame) and the pipeline, with the
/// pipeline's own grid config; returns the last snapshot.
inline predmap::PredictionMapSet::ConstPtr runCamera(predmap::Pipeline& pipeline,
                                                     const predmap::sim::Scenario& sc, int frames,
                                                     double fps, float noise = 0.f) {
  const predmap::sim::Simulation sim(sc.scene);
  predmap::sim::DepthCamera camera;
  predmap::sim::DepthNoise n;
  n.sigma_quadratic = noise;
  predmap::PredictionMapSet::ConstPtr set;
  for (int f = 0; f < frames; ++f) {
    n.seed = static_cast<std::uint32_t>(f + 1);
    camera.setNoise(n);
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    camera.render(sim.sceneAt(f / fps), sc.camera_pose, *cloud);
    set = pipeline.update<pcl::PointXYZ>(cloud, sc.camera_pose, f / fps);
  }
  return set;
}

}  // namespace predmap_test
