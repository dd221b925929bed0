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
    // The camera's pose is each file's VIEWPOINT (predmap_sim writes it there and in
    // poses.txt); the frames are 15 fps apart.
    for (int f = 0; f <= 10; ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "cloud_%04d.pcd", f);
      auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      predmap::loadPcd(kDemo + name, *cloud);
      Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
      pose.translation() = cloud->sensor_origin_.head<3>();
      pose.linear() = cloud->sensor_orientation_.toRotationMatrix();
      p->update<pcl::PointXYZ>(cloud, pose, f / 15.0);
    }
    return p;
  }();
  return *pipeline;
}

void countUnknown(benchmark::State& state, const predmap::HeightGrid& g) {
  state.counters["unknown_share"] = 1.0 - static_cast<double>(g.countKnown()) / g.size();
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
