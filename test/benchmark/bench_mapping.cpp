// The online global map: GlobalMap::integrateHeights on the fig5 camera's projected grids
// (640x480, 2 cm cells, 5 cm voxels; 2 cm for comparison), against OctoMap's own insertion of the
// same frame (BM_OctomapInsertCloud, every voxel of every ray), in one run.
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/mapping/global_map.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>

#include <benchmark/benchmark.h>

#include <vector>

namespace {

struct Frames {
  std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> clouds;
  std::vector<predmap::HeightGrid>
      grids;  // projected and median-filtered, as the pipeline maps them
};

// The first 30 frames (1 s at 30 fps) of fig5, rendered once.
const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    const auto sc = predmap::sim::fig5Scenario();
    const predmap::sim::Simulation sim(sc.scene);
    predmap::HeightGridProjection<pcl::PointXYZ> proj;
    proj.setGridGeometry(sc.grid);
    proj.setHeightBand(-1.f, 2.5f);
    proj.setSensorPose(sc.camera_pose);
    for (int i = 0; i < 30; ++i) {
      auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      predmap::sim::DepthCamera().render(sim.sceneAt(i / 30.0), sc.camera_pose, *c);
      proj.setInputCloud(c);
      predmap::HeightGrid raw, filtered;
      proj.filter(raw);
      predmap::MedianFilter3x3().filter(raw, filtered);
      out.clouds.push_back(c);
      out.grids.push_back(filtered);
    }
    return out;
  }();
  return f;
}

// One integration into a map that has seen the sequence before (steady state: the moving
// boxes are not excluded here, so each frame also clears where they were); the argument is
// the voxel size in cm (5: the pipeline's default; 2: the grid's cells).
void BM_GlobalMapUpdate(benchmark::State& state) {
  const Frames& f = frames();
  const auto sc = predmap::sim::fig5Scenario();
  const Eigen::Vector3f origin = sc.camera_pose.translation();
  predmap::GlobalMap map(0.01 * static_cast<double>(state.range(0)));  // voxel size, cm
  predmap::GlobalMap::Integration params;
  for (const auto& g : f.grids) map.integrateHeights(g, nullptr, origin, -1.f, 2.5f, params);
  std::size_t i = 0, columns = 0, cleared = 0;
  for (auto _ : state) {
    const auto s =
        map.integrateHeights(f.grids[i++ % f.grids.size()], nullptr, origin, -1.f, 2.5f, params);
    columns += s.columns;
    cleared += s.cleared;
  }
  state.counters["columns"] = static_cast<double>(columns) / state.iterations();
  state.counters["cleared"] = static_cast<double>(cleared) / state.iterations();
  state.counters["nodes"] = static_cast<double>(map.size());
}
BENCHMARK(BM_GlobalMapUpdate)->Arg(5)->Arg(2)->Unit(benchmark::kMillisecond);

// The raster of a window that follows the robot: each iteration moves the 200 x 200 window
// by range(0) cells along x and back (a shift: the entered strip is computed from the
// tree), or with range(0) = 0 by half a cell (not a whole-cell move: the full recomputation
// a window change cost before, the baseline).
void BM_GlobalMapRasterMove(benchmark::State& state) {
  const Frames& f = frames();
  const auto sc = predmap::sim::fig5Scenario();
  predmap::GlobalMap map(0.05);
  predmap::GlobalMap::Integration params;
  for (const auto& g : f.grids)
    map.integrateHeights(g, nullptr, sc.camera_pose.translation(), -1.f, 2.5f, params);
  const int cells = static_cast<int>(state.range(0));
  const predmap::GridGeometry a = sc.grid;
  const predmap::GridGeometry b =
      cells > 0 ? a.moved(predmap::Index(0, cells))
                : predmap::GridGeometry(a.origin() + predmap::Position(0.01f, 0.f), a.resolution(),
                                        a.rows(), a.cols());
  std::size_t i = 0, known = 0;
  for (auto _ : state) known += map.heightRaster(i++ % 2 ? a : b, -1.f, 2.5f).countKnown();
  state.counters["known"] = static_cast<double>(known) / state.iterations();
}
BENCHMARK(BM_GlobalMapRasterMove)->Arg(0)->Arg(5)->Arg(25)->Unit(benchmark::kMillisecond);

// OctoMap's insertPointCloud of the whole 640x480 frame (up to 4.5 m), the baseline.
void BM_OctomapInsertCloud(benchmark::State& state) {
  const Frames& f = frames();
  const auto sc = predmap::sim::fig5Scenario();
  predmap::GlobalMap map(0.05);
  std::size_t i = 0;
  for (auto _ : state) map.insertCloud(*f.clouds[i++ % f.clouds.size()], sc.camera_pose, 4.5);
}
BENCHMARK(BM_OctomapInsertCloud)->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace
