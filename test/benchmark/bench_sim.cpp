// Simulator: rendering one 640x480 frame of the fig5 scene.
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <benchmark/benchmark.h>

namespace {

void BM_SimRender(benchmark::State& state) {
  const predmap::sim::Scenario s = predmap::sim::fig5Scenario();
  const predmap::sim::Simulation sim(s.scene);
  predmap::sim::DepthCamera cam;
  predmap::sim::DepthNoise noise;
  noise.sigma_quadratic = 0.002f;
  cam.setNoise(noise);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  double t = 0.0;
  for (auto _ : state) {
    cam.render(sim.sceneAt(t), s.camera_pose, cloud);
    t = t < 3.0 ? t + 1.0 / 30.0 : 0.0;
    benchmark::DoNotOptimize(cloud.data());
  }
}
BENCHMARK(BM_SimRender)->Unit(benchmark::kMillisecond);

void BM_SimTopView(benchmark::State& state) {
  const predmap::sim::Scenario s = predmap::sim::fig5Scenario();
  for (auto _ : state) benchmark::DoNotOptimize(predmap::sim::renderTopView(s.scene, s.grid));
}
BENCHMARK(BM_SimTopView)->Unit(benchmark::kMillisecond);

}  // namespace
