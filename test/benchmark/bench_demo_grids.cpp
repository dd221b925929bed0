// The grid stages on the demo's own grids: pcd/fig5's QVGA frames (noisy, sparse beyond
// ~3 m: every other row of the far floor is empty) run through the pipeline the way
// scripts/demo runs them (the survey's global map seeded), and the median filter and the
// segmentation timed on frame 10's grids. Compare with BM_MedianFilter/200 and
// BM_Segmentation/200 (the simulator's 200 x 200 grid) in the same run.
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/io/pcd_file.h>
#include <predmap/mapping/global_map.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>

#include <pcl/point_types.h>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

namespace {

const std::string kDemo = std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5/";

// The pipeline after frames 0-10 of the demo: raw (projected) and filtered heights.
const predmap::Pipeline& demoPipeline() {
  static const std::unique_ptr<predmap::Pipeline> pipeline = [] {
    predmap::PipelineConfig config;
    config.grid = predmap::GridGeometry(predmap::Position(0.5f, -2.f), 0.02f, 200, 200);
    auto p = std::make_unique<predmap::Pipeline>(config);
    p->setGlobalMap(
        std::make_shared<predmap::GlobalMap>(predmap::GlobalMap::load(kDemo + "global_map.bt")));
    std::ifstream poses(kDemo + "poses.txt");
    double t, x, y, z, qx, qy, qz, qw;
    for (int f = 0; f <= 10 && poses >> t >> x >> y >> z >> qx >> qy >> qz >> qw; ++f) {
      Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
      pose.translation() = Eigen::Vector3f(x, y, z);
      pose.linear() = Eigen::Quaternionf(qw, qx, qy, qz).normalized().toRotationMatrix();
      char name[32];
      std::snprintf(name, sizeof name, "cloud_%04d.pcd", f);
      auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      predmap::loadPcd(kDemo + name, *cloud);
      p->update<pcl::PointXYZ>(cloud, pose, t);
    }
    return p;
  }();
  return *pipeline;
}

void countUnknown(benchmark::State& state, const predmap::HeightGrid& g) {
  std::size_t unknown = 0;
  const float* h = g.data().data();
  for (std::size_t i = 0; i < g.size(); ++i) unknown += !(h[i] == h[i]);
  state.counters["unknown_share"] = static_cast<double>(unknown) / g.size();
}

void BM_MedianFilterDemo(benchmark::State& state) {
  const predmap::HeightGrid& in = demoPipeline().rawHeights();
  predmap::HeightGrid out;
  predmap::MedianFilter3x3 mf;
  for (auto _ : state) {
    mf.filter(in, out);
    benchmark::DoNotOptimize(out.data().data());
  }
  countUnknown(state, in);
}
BENCHMARK(BM_MedianFilterDemo)->Unit(benchmark::kMillisecond);

void BM_SegmentationDemo(benchmark::State& state) {
  const predmap::HeightGrid& in = demoPipeline().heights();
  predmap::NormalGrid normals;
  predmap::GridNormals().compute(in, normals);
  predmap::PlanarSegmentation seg;
  predmap::SegmentationResult out;
  for (auto _ : state) {
    seg.segment(in, normals, out);
    benchmark::DoNotOptimize(out.labels.data().data());
  }
  state.counters["segments"] = static_cast<double>(out.segments.size());
  countUnknown(state, in);
}
BENCHMARK(BM_SegmentationDemo)->Unit(benchmark::kMillisecond);

}  // namespace
