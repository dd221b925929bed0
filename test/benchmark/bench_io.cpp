// Loading PCD files: predmap's checked loader against pcl::io::loadPCDFile, on the bundled
// QVGA frame and (when PREDMAP_REAL_DATA is set) a real 640x480 XYZRGBA recording.
#include <predmap/io/pcd_file.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <benchmark/benchmark.h>

#include <cstdlib>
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

}  // namespace
