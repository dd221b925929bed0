// Segmentation of the fig5 grid: ours against PCL's region growing and organized
// multi-plane segmentation on the same grid as an organized cloud.
#include <predmap/filters/grid_cloud.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/top_view.h>

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/region_growing.h>

#include <benchmark/benchmark.h>

#include "bench_scene.h"

#include <map>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The fig5 grid (bench_scene.h): measured() as projected, grid() with its unknown cells
// set to the floor (as after shadow filling).
const predmap::HeightGrid& measured() { return predmap_bench::sceneGrid(false); }
const predmap::HeightGrid& grid() { return predmap_bench::sceneGrid(true); }

// Quality on the same grid against the scene's labels, over the measured cells (objects
// outside the view are not judged), as benchmark counters:
// floor_share = share of the floor's cells in the segment holding most of them;
// objects_merged = objects with 10% or more of their cells in that segment.
void reportQuality(benchmark::State& state, const std::vector<std::uint32_t>& labels) {
  const auto s = predmap::sim::fig5Scenario();
  const predmap::sim::TopView truth = predmap::sim::renderTopView(s.scene, s.grid);
  std::map<std::uint32_t, int> on_floor;
  int floor_cells = 0;
  const float* h = measured().data().data();
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (truth.labels.data().data()[i] == 0 && !std::isnan(h[i]))
      ++floor_cells, ++on_floor[labels[i]];
  std::uint32_t floor = 0;
  int most = 0;
  for (const auto& [l, n] : on_floor)
    if (l != 0 && n > most) floor = l, most = n;
  std::map<std::uint32_t, std::pair<int, int>> objects;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::uint32_t t = truth.labels.data().data()[i];
    if (t == 0 || std::isnan(h[i])) continue;
    ++objects[t].first;
    objects[t].second += labels[i] == floor;
  }
  int merged = 0;
  for (const auto& [id, c] : objects) merged += c.first >= 20 && c.second * 10 >= c.first;
  state.counters["floor_share"] = static_cast<double>(most) / floor_cells;
  state.counters["objects_merged"] = merged;
}

std::vector<std::uint32_t> fromClusters(const std::vector<pcl::PointIndices>& clusters) {
  std::vector<std::uint32_t> labels(grid().size(), 0u);
  for (std::size_t k = 0; k < clusters.size(); ++k)
    for (const int i : clusters[k].indices) labels[i] = static_cast<std::uint32_t>(k + 1);
  return labels;
}

void BM_Segmentation(benchmark::State& state) {
  predmap::NormalGrid normals;
  predmap::GridNormals().compute(grid(), normals);
  predmap::PlanarSegmentation seg;
  predmap::SegmentationResult out;
  for (auto _ : state) {
    seg.segment(grid(), normals, out);
    benchmark::DoNotOptimize(out.labels.data().data());
  }
  state.counters["segments"] = static_cast<double>(out.segments.size());
  reportQuality(state, std::vector<std::uint32_t>(out.labels.data().data(),
                                                  out.labels.data().data() + out.labels.size()));
}
BENCHMARK(BM_Segmentation)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_SegmentationWithNormals(benchmark::State& state) {
  predmap::NormalGrid normals;
  predmap::GridNormals gn;
  predmap::PlanarSegmentation seg;
  predmap::SegmentationResult out;
  for (auto _ : state) {
    gn.compute(grid(), normals);
    seg.segment(grid(), normals, out);
    benchmark::DoNotOptimize(out.labels.data().data());
  }
}
BENCHMARK(BM_SegmentationWithNormals)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_PclRegionGrowing(benchmark::State& state) {
  auto cloud = std::make_shared<Cloud>();
  predmap::toPointCloud(grid(), *cloud);
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(9);
  auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
  rg.setMinClusterSize(1);
  rg.setSearchMethod(tree);
  rg.setNumberOfNeighbours(8);
  rg.setInputCloud(cloud);
  rg.setSmoothnessThreshold(static_cast<float>(15.0 / 180.0 * M_PI));
  rg.setCurvatureThreshold(0.05f);
  std::vector<pcl::PointIndices> clusters;
  for (auto _ : state) {
    ne.compute(*normals);
    rg.setInputNormals(normals);
    clusters.clear();
    rg.extract(clusters);
    benchmark::DoNotOptimize(clusters.data());
  }
  state.counters["segments"] = static_cast<double>(clusters.size());
  reportQuality(state, fromClusters(clusters));
}
BENCHMARK(BM_PclRegionGrowing)->Arg(200)->Unit(benchmark::kMillisecond);

void BM_PclOrganizedMultiPlane(benchmark::State& state) {
  auto cloud = std::make_shared<Cloud>();
  predmap::toPointCloud(grid(), *cloud);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setNormalSmoothingSize(3.f);
  ne.setInputCloud(cloud);
  auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(50);
  mps.setAngularThreshold(static_cast<float>(5.0 / 180.0 * M_PI));
  mps.setDistanceThreshold(0.01f);
  mps.setInputCloud(cloud);
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
              Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
      regions;
  for (auto _ : state) {
    ne.compute(*normals);
    mps.setInputNormals(normals);
    regions.clear();
    mps.segmentAndRefine(regions);
    benchmark::DoNotOptimize(regions.data());
  }
  // Only the plane count: the overload of segmentAndRefine that also returns the inliers
  // (needed to score it like the others) crashes in PCL 1.13 on this input.
  state.counters["planes"] = static_cast<double>(regions.size());
}
BENCHMARK(BM_PclOrganizedMultiPlane)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
