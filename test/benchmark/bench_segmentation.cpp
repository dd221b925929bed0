// Segmentation of the fig5 grid: ours against PCL's region growing and organized
// multi-plane segmentation on the same grid as an organized cloud.
#include <predmap/filters/grid_cloud.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/scenarios.h>

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/region_growing.h>

#include <benchmark/benchmark.h>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The fig5 scene seen by the head camera, projected, unknown cells set to the floor (as
// after shadow filling).
const predmap::HeightGrid& grid() {
  static const predmap::HeightGrid g = [] {
    const auto s = predmap::sim::fig5Scenario();
    auto cloud = std::make_shared<Cloud>();
    predmap::sim::DepthCamera().render(s.scene, s.camera_pose, *cloud);
    predmap::HeightGridProjection<pcl::PointXYZ> proj;
    proj.setInputCloud(cloud);
    proj.setSensorPose(s.camera_pose);
    proj.setGridGeometry(s.grid);
    predmap::HeightGrid h;
    proj.filter(h);
    h.data() = h.data().isNaN().select(0.f, h.data());
    return h;
  }();
  return g;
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
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>, Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>> regions;
  for (auto _ : state) {
    ne.compute(*normals);
    mps.setInputNormals(normals);
    regions.clear();
    mps.segmentAndRefine(regions);
    benchmark::DoNotOptimize(regions.data());
  }
  state.counters["planes"] = static_cast<double>(regions.size());
}
BENCHMARK(BM_PclOrganizedMultiPlane)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
