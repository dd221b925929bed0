// Readers on other threads query the published snapshots while the pipeline builds the next
// ones: no reader ever sees a half-built or changing map. Run under ThreadSanitizer by
// `scripts/test --tsan` (it also runs in the normal and ASan suites).
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

using namespace predmap;

namespace {

// Everything a reader can check about a snapshot without knowing the scene: it is
// complete, and a second pass over it gives the same answers as the first.
struct Reading {
  double stamp = 0;
  int maps = 0;
  double height_sum = 0;
  long dynamic_cells = 0, occupied_cells = 0;
};

Reading read(const PredictionMapSet& s) {
  Reading r;
  r.stamp = s.stamp();
  r.maps = s.mapCount();
  const GridGeometry& g = s.geometry();
  for (int k = 0; k < s.mapCount(); k += 5)
    for (int row = 0; row < g.rows(); row += 3)
      for (int col = 0; col < g.cols(); col += 3) {
        const auto c = s.cell(Index(row, col), k);
        if (std::isfinite(c.height)) r.height_sum += c.height;
        r.dynamic_cells += c.dynamic;
      }
  for (int row = 0; row < g.rows(); ++row)
    for (int col = 0; col < g.cols(); ++col) r.occupied_cells += s.occupancy(Index(row, col)) != 0;
  return r;
}

}  // namespace

TEST(SnapshotThreads, ReadersNeverSeeAHalfBuiltMap) {
  const sim::Scenario sc = sim::fig5Scenario();
  const sim::Simulation sim(sc.scene);
  const int frames = 24;
  std::vector<HeightGrid> grids;
  for (int f = 0; f < frames; ++f)
    grids.push_back(sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights);
  PipelineConfig config;
  config.grid = sc.grid;
  Pipeline pipeline(config);
  std::atomic<bool> done{false};
  std::atomic<long> reads{0}, mismatches{0}, incomplete{0};
  auto reader = [&]() {
    double last_stamp = -1.0;
    while (!done.load()) {
      const PredictionMapSet::ConstPtr s = pipeline.latest();
      if (!s) continue;
      const Reading a = read(*s);
      const Reading b = read(*s);  // the builder may be writing another slot meanwhile
      if (a.stamp != b.stamp || a.height_sum != b.height_sum ||
          a.dynamic_cells != b.dynamic_cells || a.occupied_cells != b.occupied_cells)
        ++mismatches;
      if (a.maps != 21 || a.stamp < last_stamp) ++incomplete;
      last_stamp = a.stamp;
      ++reads;
    }
  };
  std::thread r1(reader), r2(reader);
  for (int f = 0; f < frames; ++f) {
    pipeline.update(grids[f], f / 30.0);
    std::this_thread::yield();
  }
  // Keep the readers going until each has had a few snapshots.
  while (reads.load() < 20) std::this_thread::yield();
  done = true;
  r1.join();
  r2.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_EQ(incomplete.load(), 0);
  EXPECT_GE(reads.load(), 20);
  EXPECT_DOUBLE_EQ(pipeline.latest()->stamp(), (frames - 1) / 30.0);
}
