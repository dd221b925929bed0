// Tracking building blocks.
#include <predmap/tracking/assignment.h>
#include <predmap/tracking/motion_predictor.h>

#include <benchmark/benchmark.h>

#include <random>

namespace {

// n objects that moved a little between frames, with the tracker's Gaussian score turned
// into a cost (a - a exp(-k r^2)).
void BM_Assignment(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 4.0), jitter(-0.02, 0.02);
  std::vector<Eigen::Vector2d> prev(n), cur(n);
  for (int i = 0; i < n; ++i) {
    prev[i] = Eigen::Vector2d(u(rng), u(rng));
    cur[i] = prev[i] + Eigen::Vector2d(jitter(rng), jitter(rng));
  }
  Eigen::MatrixXd cost(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      cost(i, j) = 1.0 - std::exp(-20.0 * (cur[i] - prev[j]).squaredNorm());
  predmap::Assignment solver;
  predmap::AssignmentResult r;
  for (auto _ : state) {
    solver.solve(cost, 0.45, r);
    benchmark::DoNotOptimize(r.row_to_col.data());
  }
}
BENCHMARK(BM_Assignment)->Arg(6)->Arg(200)->Unit(benchmark::kMillisecond);

// Fitting one track of 10 frames (0.3 s at 30 fps) and predicting 20 steps.
void BM_MotionFit(benchmark::State& state) {
  predmap::TrackHistory h;
  for (int k = 0; k < 10; ++k) {
    const double t = k / 30.0;
    h.push_back({t, Eigen::Vector2f(static_cast<float>(1.0 + 1.2 * t - 1.47 * t * t), 0.5f)});
  }
  predmap::MotionPredictor predictor;
  predmap::MotionModel model;
  for (auto _ : state) {
    predictor.fit(h, model);
    for (int k = 1; k <= 20; ++k) benchmark::DoNotOptimize(model.predict(h.back().stamp + 0.5 * k));
  }
}
BENCHMARK(BM_MotionFit)->Unit(benchmark::kMicrosecond);

}  // namespace

#include <predmap/filters/median_filter_3x3.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>
#include <predmap/tracking/object_detection.h>
#include <predmap/tracking/object_tracker.h>

namespace {

// Detection + association + prediction for the fig5 scene: one frame's segmentation is
// prepared outside the loop; each iteration detects its objects and updates a tracker
// that has seen the previous frames (so every track refits its motion model).
void BM_Tracking(benchmark::State& state) {
  const auto sc = predmap::sim::fig5Scenario();
  const predmap::sim::Simulation sim(sc.scene);
  predmap::MedianFilter3x3 median;
  predmap::GridNormals gn;
  predmap::PlanarSegmentation seg;
  predmap::ObjectDetection det;
  predmap::ObjectTracker tracker;
  predmap::HeightGrid grid;
  predmap::NormalGrid n;
  predmap::SegmentationResult result;
  std::vector<predmap::Object> objects;
  double t = 0.0;
  for (int k = 0; k < 10; ++k, t += 1.0 / 30.0) {  // warm-up: 10 frames of history
    median.filter(predmap::sim::renderTopView(sim.sceneAt(t), sc.grid).heights, grid);
    gn.compute(grid, n);
    seg.segment(grid, n, result);
    det.detect(grid, result, t, objects);
    tracker.update(objects, t);
  }
  for (auto _ : state) {
    det.detect(grid, result, t, objects);
    tracker.update(objects, t);
    t += 1.0 / 30.0;
    benchmark::DoNotOptimize(tracker.tracks().data());
  }
  state.counters["objects"] = static_cast<double>(objects.size());
  std::size_t cells = 0;
  for (const auto& o : objects) cells += o.cells.size();
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["segments"] = static_cast<double>(result.segments.size());
}
BENCHMARK(BM_Tracking)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// A cluttered scene: 200 objects drifting a little each frame, through the gated path.
void BM_Tracking200Objects(benchmark::State& state) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 8.f), step(-0.03f, 0.03f);
  std::vector<predmap::Object> objects(200);
  for (auto& o : objects) o.centroid = Eigen::Vector3f(u(rng), u(rng), 0.1f);
  predmap::ObjectTracker tracker;
  double t = 0.0;
  for (auto _ : state) {
    for (auto& o : objects) o.centroid += Eigen::Vector3f(step(rng), step(rng), 0.f);
    tracker.update(objects, t);
    t += 1.0 / 30.0;
    benchmark::DoNotOptimize(tracker.tracks().data());
  }
}
BENCHMARK(BM_Tracking200Objects)->Name("BM_Tracking/200objects")->Unit(benchmark::kMillisecond);

}  // namespace
