// Loading PCD files: predmap's checked loader against pcl::io::loadPCDFile, on the bundled
// QVGA frame and (when PREDMAP_REAL_DATA is set) a real 640x480 XYZRGBA recording; and
// saving / loading a 200 x 200 set of 21 prediction maps (issue 14: load <= 5 ms).
#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

std::string file(int which) {
  if (which == 0) return std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5/cloud_0005.pcd";
  const char* real = std::getenv("PREDMAP_REAL_DATA");
  return real ? std::string(real) + "/scenes/five_people.pcd" : "";
}

void BM_LoadPcd(benchmark::State& state) {
  const std::string path = file(static_cast<int>(state.range(0)));
  if (path.empty()) return state.SkipWithError("PREDMAP_REAL_DATA not set");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (auto _ : state) {
    predmap::loadPcd(path, cloud);
    benchmark::DoNotOptimize(cloud.data());
  }
  state.counters["points"] = static_cast<double>(cloud.size());
}
BENCHMARK(BM_LoadPcd)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_PclLoadPcd(benchmark::State& state) {
  const std::string path = file(static_cast<int>(state.range(0)));
  if (path.empty()) return state.SkipWithError("PREDMAP_REAL_DATA not set");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (auto _ : state) {
    pcl::io::loadPCDFile(path, cloud);
    benchmark::DoNotOptimize(cloud.data());
  }
  state.counters["points"] = static_cast<double>(cloud.size());
}
BENCHMARK(BM_PclLoadPcd)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// fig5 after 0.3 s of true top views: 200 x 200 cells, 21 maps, three moving objects.
predmap::PredictionMapSet::ConstPtr fig5Maps() {
  const predmap::sim::Scenario sc = predmap::sim::fig5Scenario();
  predmap::PipelineConfig c;
  c.grid = sc.grid;
  predmap::Pipeline pipeline(c);
  const predmap::sim::Simulation sim(sc.scene);
  predmap::PredictionMapSet::ConstPtr set;
  for (int f = 0; f <= 9; ++f)
    set = pipeline.update(predmap::sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights,
                          f / 30.0);
  return set;
}

std::string mapsFile() {
  return (std::filesystem::temp_directory_path() / "predmap_bench_maps.bin").string();
}

void BM_SavePredictionMaps(benchmark::State& state) {
  const auto set = fig5Maps();
  for (auto _ : state) set->save(mapsFile());
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(mapsFile()));
  state.counters["maps"] = set->mapCount();
}
BENCHMARK(BM_SavePredictionMaps)->Unit(benchmark::kMillisecond);

void BM_LoadPredictionMaps(benchmark::State& state) {
  fig5Maps()->save(mapsFile());
  for (auto _ : state) benchmark::DoNotOptimize(predmap::PredictionMapSet::load(mapsFile()));
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(mapsFile()));
  std::filesystem::remove(mapsFile());
}
BENCHMARK(BM_LoadPredictionMaps)->Unit(benchmark::kMillisecond);

}  // namespace
