// A Pipeline cycle does not allocate on the heap once it has seen the scene: malloc and
// friends are interposed (glibc's __libc_* entry points) and counted around the cycles.
// Its own executable, because the interposition covers the whole process; not built under
// sanitizers, which interpose malloc themselves.
#include <predmap/filters/height_grid_projection.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/static_map.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
std::atomic<long> g_allocations{0};
}

extern "C" {
void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) { return memalign(a, n); }
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  void* p = memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}

using namespace predmap;

namespace {

// Runs the fig5 clouds from frame 0; counts the heap allocations of each cycle from frame
// `from` on. A reader holds one snapshot throughout and picks up a new one every third
// cycle, as a planner would; so the pool needs three slots (published, held, being built).
// The first cycles fill them and size every buffer to the scene.
struct Allocations {
  long cycles = 0, total = 0;
};

Allocations countAllocations(Pipeline& pipeline, int from, int to, bool expect_none) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  PredictionMapSet::ConstPtr held;
  Allocations a;
  for (int f = 0; f < to; ++f) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    sim::DepthCamera().render(sim.sceneAt(f / 30.0), sc.camera_pose, *cloud);
    const long before = g_allocations.load();
    auto set = pipeline.update<pcl::PointXYZ>(cloud, sc.camera_pose, f / 30.0);
    const long n = g_allocations.load() - before;
    if (f % 3 == 0) held = set;  // the reader picks up a new snapshot now and then
    if (f < from) continue;
    a.cycles += n > 0;
    a.total += n;
    if (expect_none) {
      EXPECT_EQ(n, 0) << "frame " << f << ": " << n << " heap allocations";
    }
  }
  return a;
}

}  // namespace

// With a given global map and no online mapping: nothing allocates after the first cycles.
TEST(PipelineAllocation, NoHeapAllocationPerCycleAfterTheFirst) {
  const sim::Scenario sc = sim::fig5Scenario();
  PipelineConfig config;
  config.grid = sc.grid;
  config.mapping.enabled = false;
  // Noise-free clouds: no depth smoothing (it would blend small depth jumps there; its own
  // scratch is checked in ProjectionWithDepthSmoothing below).
  config.depth_smoothing = 0.f;
  Pipeline pipeline(config);
  pipeline.setGlobalMap(
      std::make_shared<GlobalMap>(sim::buildStaticMap(sc.scene, {sc.camera_pose})));
  EXPECT_EQ(countAllocations(pipeline, 10, 30, true).cycles, 0);
  EXPECT_GT(g_allocations.load(), 0);  // the counter works: the set-up allocated
}

// Online mapping allocates only while the map grows (new voxels, the boxes that come to
// rest joining it); once the scene is mapped, a rare new voxel (the ball's edge when its
// detection misses a cell) is all: no scratch buffer of the integration is allocated per
// frame (that would be 15 cycles here).
TEST(PipelineAllocation, OnlineMappingStopsAllocatingOnceTheSceneIsMapped) {
  const sim::Scenario sc = sim::fig5Scenario();
  PipelineConfig config;
  config.grid = sc.grid;
  config.depth_smoothing = 0.f;  // noise-free clouds
  Pipeline pipeline(config);
  const Allocations a = countAllocations(pipeline, 60, 90, false);
  // A new voxel costs a handful of allocations (the tree's nodes down to it, its measured
  // height); seen here: 2 cycles with 8 and 12.
  EXPECT_LE(a.cycles, 3);
  EXPECT_LE(a.total, 40);
  EXPECT_EQ(pipeline.integratedFrames(), 45u) << "every second frame";
}

// The depth smoothing's scratch rows are sized by the first cloud and kept: projecting the
// next noisy VGA cloud of the same size allocates nothing.
TEST(PipelineAllocation, ProjectionWithDepthSmoothing) {
  const sim::Scenario sc = sim::fig5Scenario();
  sim::DepthCamera camera;
  sim::DepthNoise noise;
  noise.sigma_quadratic = 0.002f;
  camera.setNoise(noise);
  auto first = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto second = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  camera.render(sc.scene, sc.camera_pose, *first);
  noise.seed = 2;
  camera.setNoise(noise);
  camera.render(sc.scene, sc.camera_pose, *second);
  HeightGridProjection<pcl::PointXYZ> proj;
  proj.setSensorPose(sc.camera_pose);
  proj.setGridGeometry(sc.grid);
  proj.setDepthSmoothing(0.0025f);
  HeightGrid grid;
  proj.setInputCloud(first);
  proj.filter(grid);
  proj.setInputCloud(second);
  const long before = g_allocations.load();
  proj.filter(grid);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(grid.countKnown(), 20000u);
}
