// The whole cycle: median filter, shadow filling, normals, segmentation, detection,
// tracking and 20 prediction maps, on the fig5 scene with its three moving objects; from a
// height grid (BM_FullCycle/N for N x N cells of 2 cm) and from the 640x480 cloud
// (BM_FullCycleFromCloud, projection included).
//
// fig5's sliding boxes stop after 0.41 s and 0.52 s, so every iteration replays the first
// ten frames (untimed) into a fresh pipeline and times the eleventh cycle (t = 0.33 s),
// when all three objects move and have ten frames of history: manual time, one cycle.
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/static_map.h>
#include <predmap/sim/top_view.h>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>

namespace {

constexpr int kWarmup = 10;  // frames before the timed one, at 30 fps

predmap::GridGeometry gridOfSize(int n) {
  // 2 cm cells centred where the scenario's 200 x 200 grid is centred, (2.5, 0).
  const float half = 0.01f * n;
  return predmap::GridGeometry(predmap::Position(2.5f - half, -half), 0.02f, n, n);
}

std::shared_ptr<predmap::GlobalMap> staticMap() {
  static const auto map = [] {
    const auto sc = predmap::sim::fig5Scenario();
    return std::make_shared<predmap::GlobalMap>(
        predmap::sim::buildStaticMap(sc.scene, {sc.camera_pose}));
  }();
  return map;
}

void addStageCounters(benchmark::State& state, const predmap::StageTimes& sum, double n,
                      const predmap::PredictionMapSet& set) {
  const auto avg = [&](double ms) { return benchmark::Counter(ms / n); };
  state.counters["projection_ms"] = avg(sum.projection);
  state.counters["median_ms"] = avg(sum.median);
  state.counters["shadow_ms"] = avg(sum.shadow_filling);
  state.counters["holes_ms"] = avg(sum.hole_filling);
  state.counters["normals_ms"] = avg(sum.normals);
  state.counters["segmentation_ms"] = avg(sum.segmentation);
  state.counters["detection_ms"] = avg(sum.detection);
  state.counters["tracking_ms"] = avg(sum.tracking);
  state.counters["prediction_ms"] = avg(sum.prediction);
  state.counters["mapping_ms"] = avg(sum.mapping);
  state.counters["dynamic_objects"] = static_cast<double>(set.objects().size());
  state.counters["snapshot_KiB"] = set.memoryBytes() / 1024.0;
}

void accumulate(predmap::StageTimes& sum, const predmap::StageTimes& t) {
  sum.projection += t.projection, sum.median += t.median, sum.shadow_filling += t.shadow_filling;
  sum.hole_filling += t.hole_filling;
  sum.normals += t.normals, sum.segmentation += t.segmentation, sum.detection += t.detection;
  sum.tracking += t.tracking, sum.prediction += t.prediction, sum.mapping += t.mapping,
      sum.total += t.total;
}

// Height grids with 5 mm of Gaussian noise (about what survives projection), one per frame.
void BM_FullCycle(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto sc = predmap::sim::fig5Scenario();
  const predmap::sim::Simulation sim(sc.scene);
  predmap::PipelineConfig config;
  config.grid = gridOfSize(n);
  std::vector<predmap::HeightGrid> frames;
  for (int f = 0; f <= kWarmup; ++f)
    frames.push_back(
        predmap::sim::renderTopView(sim.sceneAt(f / 30.0), config.grid, 0.005f, f + 1).heights);
  predmap::StageTimes sum;
  predmap::PredictionMapSet::ConstPtr set;
  double cycles = 0;
  for (auto _ : state) {
    predmap::Pipeline pipeline(config);
    pipeline.setGlobalMap(staticMap());
    for (int f = 0; f < kWarmup; ++f) pipeline.update(frames[f], f / 30.0);
    const auto start = std::chrono::steady_clock::now();
    set = pipeline.update(frames[kWarmup], kWarmup / 30.0);
    state.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    accumulate(sum, pipeline.timings());
    ++cycles;
  }
  addStageCounters(state, sum, cycles, *set);
  state.counters["cells"] = static_cast<double>(n) * n;
}
BENCHMARK(BM_FullCycle)
    ->Arg(100)
    ->Arg(200)
    ->Arg(300)
    ->Arg(400)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// The depth camera's 640x480 clouds of the same frames, projected into the 200 x 200 grid,
// as a user runs it: the online global map built from the clouds (integrated every second
// frame), so each iteration times frames 10 and 11 and reports their mean (the amortized
// cycle, mapping included). The argument: 1 with hole filling (the default), 0 without; 2:
// the set-up before online mapping existed, for comparisons with older runs (a static map
// built offline, no online mapping, hole filling on; one cycle, frame 10); 3: as 1 with the
// camera's depth noise (0.002 z^2, as the bundled samples and the evaluations have it),
// which a user's camera always has: more unknown cells and partial windows downstream.
void BM_FullCycleFromCloud(benchmark::State& state) {
  const auto sc = predmap::sim::fig5Scenario();
  const predmap::sim::Simulation sim(sc.scene);
  predmap::PipelineConfig config;
  config.grid = sc.grid;
  if (state.range(0) == 0) config.hole_filling.max_gap = 0;
  const bool offline_map = state.range(0) == 2;
  if (offline_map) config.mapping.enabled = false;
  std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> clouds;
  for (int f = 0; f <= kWarmup + 1; ++f) {
    predmap::sim::DepthCamera camera;
    if (state.range(0) == 3) {
      predmap::sim::DepthNoise noise;
      noise.sigma_quadratic = 0.002f;
      noise.seed = static_cast<std::uint32_t>(f + 1);
      camera.setNoise(noise);
    }
    auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    camera.render(sim.sceneAt(f / 30.0), sc.camera_pose, *c);
    clouds.push_back(c);
  }
  predmap::StageTimes sum;
  predmap::PredictionMapSet::ConstPtr set;
  double cycles = 0;
  for (auto _ : state) {
    predmap::Pipeline pipeline(config);
    if (offline_map) pipeline.setGlobalMap(staticMap());
    for (int f = 0; f < kWarmup; ++f)
      pipeline.update<pcl::PointXYZ>(clouds[f], sc.camera_pose, f / 30.0);
    double seconds = 0;
    const int timed = offline_map ? 1 : 2;
    for (int f = kWarmup; f < kWarmup + timed; ++f) {
      const auto start = std::chrono::steady_clock::now();
      set = pipeline.update<pcl::PointXYZ>(clouds[f], sc.camera_pose, f / 30.0);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      accumulate(sum, pipeline.timings());
      ++cycles;
    }
    state.SetIterationTime(seconds / timed);
  }
  addStageCounters(state, sum, cycles, *set);
}
BENCHMARK(BM_FullCycleFromCloud)
    ->Arg(1)
    ->Arg(0)
    ->Arg(2)
    ->Arg(3)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// A robot walking with the camera (the walk scenario's first 3 s at 30 fps: 1.5 m): each
// iteration runs the 90 frames in a fresh pipeline and reports the mean cycle (mapping
// included). Arg 1: the grid follows the camera (about six moves of 12-13 cells, each
// shifting the raster); arg 0: the same frames on the fixed grid, the baseline.
void BM_FullCycleWalking(benchmark::State& state) {
  const auto sc = predmap::sim::walkScenario();
  const predmap::sim::Simulation sim(sc.scene);
  constexpr int kFrames = 90;
  std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> clouds;
  for (int f = 0; f < kFrames; ++f) {
    auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    predmap::sim::DepthCamera().render(sim.sceneAt(f / 30.0), sc.cameraPoseAt(f / 30.0), *c);
    clouds.push_back(c);
  }
  predmap::PipelineConfig config;
  config.follow.enabled = state.range(0) == 1;
  predmap::StageTimes sum;
  predmap::PredictionMapSet::ConstPtr set;
  double cycles = 0, moves = 0;
  for (auto _ : state) {
    predmap::Pipeline pipeline(config);
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < kFrames; ++f) {
      set = pipeline.update<pcl::PointXYZ>(clouds[f], sc.cameraPoseAt(f / 30.0), f / 30.0);
      accumulate(sum, pipeline.timings());
      ++cycles;
    }
    state.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / kFrames);
    moves += static_cast<double>(pipeline.gridMoves());
  }
  addStageCounters(state, sum, cycles, *set);
  state.counters["moves"] = moves / static_cast<double>(state.iterations());
}
BENCHMARK(BM_FullCycleWalking)->Arg(1)->Arg(0)->UseManualTime()->Unit(benchmark::kMillisecond);

// The cycle must not grow with the map's age: after N frames (the first 30 frames of fig5
// replayed in a loop at increasing stamps, so the map keeps being integrated and the
// objects keep moving), the mean of the next 10 cycles.
void BM_FullCycleAfterFrames(benchmark::State& state) {
  const auto sc = predmap::sim::fig5Scenario();
  const predmap::sim::Simulation sim(sc.scene);
  predmap::PipelineConfig config;
  config.grid = sc.grid;
  std::vector<pcl::PointCloud<pcl::PointXYZ>::ConstPtr> clouds;
  for (int f = 0; f < 30; ++f) {
    auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    predmap::sim::DepthCamera().render(sim.sceneAt(f / 30.0), sc.camera_pose, *c);
    clouds.push_back(c);
  }
  const long age = state.range(0);
  predmap::StageTimes sum;
  predmap::PredictionMapSet::ConstPtr set;
  double cycles = 0;
  for (auto _ : state) {
    predmap::Pipeline pipeline(config);
    long f = 0;
    for (; f < age; ++f) pipeline.update<pcl::PointXYZ>(clouds[f % 30], sc.camera_pose, f / 30.0);
    double seconds = 0;
    for (const long end = f + 10; f < end; ++f) {
      const auto start = std::chrono::steady_clock::now();
      set = pipeline.update<pcl::PointXYZ>(clouds[f % 30], sc.camera_pose, f / 30.0);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      accumulate(sum, pipeline.timings());
      ++cycles;
    }
    state.SetIterationTime(seconds / 10);
    state.counters["map_nodes"] = static_cast<double>(pipeline.globalMap()->size());
  }
  addStageCounters(state, sum, cycles, *set);
}
BENCHMARK(BM_FullCycleAfterFrames)
    ->Arg(10)
    ->Arg(1000)
    ->Arg(10000)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

// The footstep search only (the snapshot is prepared outside the loop): the 3 m walk of
// the gap and crossing scenarios after observing them for 1 s, with the default (anytime)
// parameters but a single greedy pass (w = 6), as the tests and the statistics use it.
#include <predmap/planning/footstep_planner.h>
#include <predmap/planning/replanning_planner.h>

#include "planning/planning_helpers.h"

namespace {

void BM_FootstepPlan(benchmark::State& state, predmap::sim::Scenario (*make)()) {
  const predmap::sim::Scenario sc = make();
  const auto set = predmap_test::observe(sc, 1.0);
  predmap::FootstepPlanner::Parameters p;
  p.initial_weight = p.heuristic_weight = 6.f;
  p.time_budget_ms = 1e6;
  p.max_expansions = 60000;
  predmap::FootstepPlanner planner(p);
  predmap::Plan plan;
  for (auto _ : state) {
    plan = planner.plan(set, predmap_test::taskStart(), predmap_test::taskGoal());
    benchmark::DoNotOptimize(plan.footsteps.data());
  }
  state.counters["expansions"] = static_cast<double>(plan.expansions);
  state.counters["footsteps"] = static_cast<double>(plan.footsteps.size());
  state.counters["found"] = plan.found();
}
BENCHMARK_CAPTURE(BM_FootstepPlan, gap, &predmap::sim::gapScenario)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FootstepPlan, crossing, &predmap::sim::crossingScenario)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FootstepPlan, oncoming, &predmap::sim::oncomingScenario)
    ->Unit(benchmark::kMillisecond);

// The closed loop's cost per frame (ReplanningPlanner, warm): the walk was planned on the
// snapshot at 1 s, and is replanned on the next frame's (1/30 s later). The counter kept is
// 1 where the plan still held (checked step by step, no search), 0 where it was searched
// again (then as BM_FootstepPlan).
void BM_Replan(benchmark::State& state, predmap::sim::Scenario (*make)()) {
  const predmap::sim::Scenario sc = make();
  const auto before = predmap_test::observe(sc, 1.0);
  const auto after = predmap_test::observe(sc, 1.0 + 1.0 / 30);
  predmap::ReplanningPlanner::Parameters p;
  p.planner.initial_weight = p.planner.heuristic_weight = 6.f;
  p.planner.max_expansions = 5000;  // the closed loop's (test/eval/closed_loop.h)
  predmap::ReplanningPlanner warm(p);
  const auto feet = predmap::FootstepPlanner::feetAt(predmap_test::taskStart(),
                                                     p.planner.robot.stance_width, NAN);
  warm.start(feet.first, feet.second, predmap_test::taskGoal(), 0.0);
  warm.replan(before, before->stamp());
  predmap::ReplanningPlanner planner = warm;
  predmap::ReplanningPlanner::Status status{};
  for (auto _ : state) {
    state.PauseTiming();
    planner = warm;  // the same walk every time (a new plan would be kept the next time)
    state.ResumeTiming();
    status = planner.replan(after, after->stamp());
    benchmark::DoNotOptimize(planner.footsteps().data());
  }
  state.counters["kept"] = status == predmap::ReplanningPlanner::Status::Kept;
  state.counters["footsteps"] = static_cast<double>(planner.footsteps().size());
  state.counters["to_goal"] = planner.endsAtGoal();
}
BENCHMARK_CAPTURE(BM_Replan, gap, &predmap::sim::gapScenario)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Replan, crossing, &predmap::sim::crossingScenario)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Replan, oncoming, &predmap::sim::oncomingScenario)
    ->Unit(benchmark::kMillisecond);

}  // namespace
