// A Pipeline cycle does not allocate on the heap once it has seen the scene: malloc and
// friends are interposed (glibc's __libc_* entry points) and counted around the cycles.
// Its own executable, because the interposition covers the whole process; not built under
// sanitizers, which interpose malloc themselves.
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

TEST(PipelineAllocation, NoHeapAllocationPerCycleAfterTheFirst) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> clouds;
  for (int f = 0; f < 30; ++f) {
    auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    sim::DepthCamera().render(sim.sceneAt(f / 30.0), sc.camera_pose, *c);
    clouds.push_back(c);
  }
  PipelineConfig config;
  config.grid = sc.grid;
  Pipeline pipeline(config);
  pipeline.setGlobalMap(std::make_shared<GlobalMap>(sim::buildStaticMap(sc.scene, {sc.camera_pose})));
  // A reader holds one snapshot throughout and picks up a new one every third cycle, as a
  // planner would; so the pool needs three slots (published, held, being built). The first
  // cycles fill them and size every buffer to the scene.
  PredictionMapSet::ConstPtr held;
  long cycles_with_allocation = 0;
  for (int f = 0; f < 30; ++f) {
    if (f < 10) {
      auto set = pipeline.update<pcl::PointXYZ>(clouds[f], sc.camera_pose, f / 30.0);
      if (f % 3 == 0) held = set;
      continue;
    }
    const long before = g_allocations.load();
    auto set = pipeline.update<pcl::PointXYZ>(clouds[f], sc.camera_pose, f / 30.0);
    const long n = g_allocations.load() - before;
    if (f % 3 == 0) held = set;  // the reader picks up a new snapshot now and then
    cycles_with_allocation += n > 0;
    EXPECT_EQ(n, 0) << "frame " << f << ": " << n << " heap allocations";
  }
  EXPECT_EQ(cycles_with_allocation, 0);
  EXPECT_GT(g_allocations.load(), 0);  // the counter works: the set-up allocated
}
