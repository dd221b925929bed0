// Foundation stages: projection, 3x3 median and normals on the fig5 scene, against PCL.
#include <predmap/filters/grid_cloud.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/segmentation/grid_normals.h>

#include <pcl/common/transforms.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/grid_minimum.h>
#include <pcl/filters/median_filter.h>
#include <pcl/search/kdtree.h>

#include <benchmark/benchmark.h>

#include "bench_scene.h"

namespace {

using predmap_bench::Cloud;
using predmap_bench::scenario;
using predmap_bench::sceneCloud;
using predmap_bench::sceneGrid;

void BM_Projection(benchmark::State& state) {
  predmap::HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(sceneCloud());
  proj.setSensorPose(scenario().camera_pose);
  proj.setGridGeometry(scenario().grid);
  predmap::HeightGrid grid;
  for (auto _ : state) {
    proj.filter(grid);
    benchmark::DoNotOptimize(grid.data().data());
  }
  state.counters["points"] = static_cast<double>(sceneCloud()->size());
}
BENCHMARK(BM_Projection)->Unit(benchmark::kMillisecond);

// The same with the Pipeline's depth smoothing (the 3x3 mean of like depths where the noise
// exceeds half a cell: rows beyond 2 m at 0.0025 z^2 on a 2 cm grid).
void BM_ProjectionSmoothed(benchmark::State& state) {
  predmap::HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(sceneCloud());
  proj.setSensorPose(scenario().camera_pose);
  proj.setGridGeometry(scenario().grid);
  proj.setDepthSmoothing(0.0025f);
  predmap::HeightGrid grid;
  for (auto _ : state) {
    proj.filter(grid);
    benchmark::DoNotOptimize(grid.data().data());
  }
}
BENCHMARK(BM_ProjectionSmoothed)->Unit(benchmark::kMillisecond);

// What a PCL user would write for it: PCL's MedianFilter over the organized cloud's depths
// (a 3 x 3 window, each point's z only), then the projection.
void BM_PclMedianDepthProjection(benchmark::State& state) {
  pcl::MedianFilter<pcl::PointXYZ> median;
  median.setInputCloud(sceneCloud());
  median.setWindowSize(3);
  auto smoothed = std::make_shared<Cloud>();
  predmap::HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(smoothed);
  proj.setSensorPose(scenario().camera_pose);
  proj.setGridGeometry(scenario().grid);
  predmap::HeightGrid grid;
  for (auto _ : state) {
    median.filter(*smoothed);
    proj.filter(grid);
    benchmark::DoNotOptimize(grid.data().data());
  }
}
BENCHMARK(BM_PclMedianDepthProjection)->Unit(benchmark::kMillisecond);

// What a PCL user would write: transform into the map frame, crop to the window, then the
// highest point per cell as GridMinimum of the negated heights.
void BM_PclProjection(benchmark::State& state) {
  const auto& g = scenario().grid;
  Cloud map_cloud;
  auto negated = std::make_shared<Cloud>();
  Cloud lowest;
  pcl::GridMinimum<pcl::PointXYZ> gm(g.resolution());
  const float x0 = g.origin().x(), y0 = g.origin().y();
  const float x1 = x0 + g.length().x(), y1 = y0 + g.length().y();
  for (auto _ : state) {
    pcl::transformPointCloud(*sceneCloud(), map_cloud, scenario().camera_pose.matrix());
    negated->clear();
    for (const auto& p : map_cloud)
      if (p.x >= x0 && p.x < x1 && p.y >= y0 && p.y < y1)
        negated->push_back(pcl::PointXYZ(p.x, p.y, -p.z));
    gm.setInputCloud(negated);
    gm.filter(lowest);
    benchmark::DoNotOptimize(lowest.data());
  }
}
BENCHMARK(BM_PclProjection)->Unit(benchmark::kMillisecond);

predmap::HeightGrid gridOfSize(int n, bool filled) {
  if (n == 200) return sceneGrid(filled);
  predmap::HeightGrid g(predmap::GridGeometry(predmap::Position(0, 0), 0.02f, n, n), 0.f);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) g(r, c) = sceneGrid(filled)(r % 200, c % 200);
  return g;
}

void BM_MedianFilter(benchmark::State& state) {
  const predmap::HeightGrid in = gridOfSize(static_cast<int>(state.range(0)), false);
  predmap::HeightGrid out;
  predmap::MedianFilter3x3 mf;
  for (auto _ : state) {
    mf.filter(in, out);
    benchmark::DoNotOptimize(out.data().data());
  }
}
BENCHMARK(BM_MedianFilter)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);

void BM_MedianFilterNoUnknown(benchmark::State& state) {
  const predmap::HeightGrid in = gridOfSize(static_cast<int>(state.range(0)), true);
  predmap::HeightGrid out;
  predmap::MedianFilter3x3 mf;
  for (auto _ : state) {
    mf.filter(in, out);
    benchmark::DoNotOptimize(out.data().data());
  }
}
BENCHMARK(BM_MedianFilterNoUnknown)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_PclMedianFilter(benchmark::State& state) {
  auto cloud = std::make_shared<Cloud>();
  predmap::toPointCloud(gridOfSize(static_cast<int>(state.range(0)), false), *cloud);
  pcl::MedianFilter<pcl::PointXYZ> mf;
  mf.setInputCloud(cloud);
  mf.setWindowSize(3);
  Cloud out;
  for (auto _ : state) {
    mf.filter(out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_PclMedianFilter)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_GridNormals(benchmark::State& state) {
  const predmap::HeightGrid in = gridOfSize(static_cast<int>(state.range(0)), true);
  predmap::NormalGrid normals;
  predmap::GridNormals gn;
  for (auto _ : state) {
    gn.compute(in, normals);
    benchmark::DoNotOptimize(normals.nz.data().data());
  }
}
BENCHMARK(BM_GridNormals)->Arg(200)->Arg(400)->Unit(benchmark::kMillisecond);

// PCL's general normal estimation (k-d tree, radius 1.5 cells = the 3x3 patch).
void BM_PclNormals(benchmark::State& state) {
  auto cloud = std::make_shared<Cloud>();
  predmap::toPointCloud(gridOfSize(static_cast<int>(state.range(0)), true), *cloud);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  ne.setRadiusSearch(1.5f * 0.02f);
  pcl::PointCloud<pcl::Normal> normals;
  for (auto _ : state) {
    ne.compute(normals);
    benchmark::DoNotOptimize(normals.data());
  }
}
BENCHMARK(BM_PclNormals)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
