// Closed-loop walks (issue 14 item 5): the robot walks the 3 m task while replanning on
// every frame it sees (closed_loop.h), with the prediction planner and with the static
// baseline in the same loop, on the presets gap, oncoming and crossing and on N random
// scenes; each walk is played against the simulator's truth. The walk preset's 6 m hall
// (goal (6, 0), beyond the first grid) runs on a grid that follows the robot and is
// reported on its own line.
// Usage: predmap_eval_replanning [N = 200] [FIRST_SEED = 1] [--top] [--fps F] [--jobs J]
//                                [--expansions E]   (each replan's budget, default 5000)
//   --top   perfect perception: the true top view of the whole grid every frame (default:
//           the head camera walking with the robot, 640 x 480 with noise, online global map)
// A task counts when its start and goal are free in the true top view and an open-loop plan
// exists there after 1 s (predmap_eval_planning's tasks with a plan); success is arriving
// within 30 s without a collision.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "eval/closed_loop.h"

using namespace predmap;
using predmap_eval::ClosedLoopResult;

namespace {

struct Task {
  std::string name;
  sim::Scenario scenario;
  bool hall = false;  // the walk preset: its own goal, a following grid, 40 s
};

// Whether the task is a walking task with an open-loop plan on the true top view.
bool planExists(const sim::Scenario& sc) {
  FootstepPlanner planner(
      predmap_eval::closedLoopPlanner(FootstepPlanner::Mode::Prediction).planner);
  const Plan plan = planner.plan(predmap_test::observe(sc, 1.0), predmap_test::taskStart(),
                                 predmap_test::taskGoal());
  return plan.found();
}

struct Stats {
  int tasks = 0, arrived = 0, collided = 0, ok = 0;
  long searches = 0, kept = 0, stops = 0, replans = 0;
  double arrival = 0;
  std::vector<double> ms;
  void add(const ClosedLoopResult& r) {
    ++tasks;
    arrived += r.arrived;
    collided += r.execution.collided;
    ok += r.ok();
    searches += r.searches, kept += r.kept, stops += r.stops;
    replans += static_cast<long>(r.replan_ms.size());
    if (r.arrived) arrival += r.arrival_time;
    ms.insert(ms.end(), r.replan_ms.begin(), r.replan_ms.end());
  }
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void printTable(const char* title, const Stats (&s)[2]) {
  std::printf("%s\n", title);
  std::printf(
      "| planner | tasks | arrived | collisions | success (arrived, no collision) | searches "
      "per walk | plan kept | stops | replan ms median / p99 / max | mean arrival s |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (int m = 0; m < 2; ++m) {
    const Stats& x = s[m];
    const double n = std::max(1, x.tasks);
    std::printf(
        "| %s | %d | %d | %d (%.1f%%) | %.1f%% | %.1f | %.0f%% | %ld | %.2f / %.1f / %.1f | %.1f "
        "|\n",
        m == 0 ? "static" : "prediction", x.tasks, x.arrived, x.collided, 100.0 * x.collided / n,
        100.0 * x.ok / n, x.searches / n, x.replans ? 100.0 * x.kept / x.replans : 0.0, x.stops,
        quantile(x.ms, 0.5), quantile(x.ms, 0.99), quantile(x.ms, 1.0),
        x.arrived ? x.arrival / x.arrived : 0.0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  predmap_eval::ClosedLoopSettings settings;
  int jobs = 2;
  std::vector<const char*> numbers;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--top"))
      settings.path = predmap_eval::InputPath::TopView;
    else if (!std::strcmp(argv[i], "--fps") && i + 1 < argc)
      settings.fps = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--expansions") && i + 1 < argc)
      predmap_eval::kClosedLoopExpansions = std::atol(argv[++i]);
    else if (!std::strcmp(argv[i], "--jobs") && i + 1 < argc)
      jobs = std::atoi(argv[++i]);
    else
      numbers.push_back(argv[i]);
  }
  const int n = numbers.size() > 0 ? std::atoi(numbers[0]) : 200;
  const int first = numbers.size() > 1 ? std::atoi(numbers[1]) : 1;
  if (n < 0 || numbers.size() > 2 || !(settings.fps >= 1 && settings.fps <= 60) || jobs < 1 ||
      jobs > 16 || predmap_eval::kClosedLoopExpansions < 1) {
    std::fprintf(stderr,
                 "usage: %s [N >= 0] [FIRST_SEED] [--top] [--fps 1..60] [--jobs 1..16] "
                 "[--expansions E >= 1]\n",
                 argv[0]);
    return 2;
  }
  std::vector<Task> tasks = {{"gap", sim::gapScenario()},
                             {"oncoming", sim::oncomingScenario()},
                             {"crossing", sim::crossingScenario()},
                             {"walk", sim::walkScenario(), true}};
  for (int seed = first; seed < first + n; ++seed)
    tasks.push_back(
        {"random " + std::to_string(seed), sim::randomScenario(static_cast<std::uint32_t>(seed))});

  Stats presets[2], random[2], hall[2];
  int skipped = 0;
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  const bool verbose = std::getenv("PREDMAP_EVAL_VERBOSE") != nullptr;
  const auto work = [&] {
    for (std::size_t i; (i = next++) < tasks.size();) {
      const Task& task = tasks[i];
      const bool preset = i < 4;
      if (!preset && !planExists(task.scenario)) {
        std::lock_guard<std::mutex> lock(mutex);
        ++skipped;
        if (verbose) std::fprintf(stderr, "%s: skipped (no open-loop plan)\n", task.name.c_str());
        continue;
      }
      ClosedLoopResult r[2];
      for (int m = 0; m < 2; ++m) {
        predmap_eval::ClosedLoopSettings s = settings;
        s.mode = m == 0 ? FootstepPlanner::Mode::Static : FootstepPlanner::Mode::Prediction;
        if (task.hall) {  // the scenario's own goal, beyond the first grid
          s.goal = RobotPose{task.scenario.goal.x(), task.scenario.goal.y(), 0.f};
          s.follow = true;
          s.time_limit = 40.0;
        }
        r[m] = predmap_eval::walkClosedLoop(task.scenario, s);
      }
      std::lock_guard<std::mutex> lock(mutex);
      for (int m = 0; m < 2; ++m) {
        (task.hall ? hall : preset ? presets : random)[m].add(r[m]);
        if (preset || verbose || !r[m].ok())
          std::fprintf(stderr, "%s %s: %s%s, %zu footsteps, %ld searches, %ld stops%s%s\n",
                       task.name.c_str(), m == 0 ? "static" : "prediction",
                       r[m].arrived ? "arrived at " : "not arrived",
                       r[m].arrived ? (std::to_string(r[m].arrival_time) + " s").c_str() : "",
                       r[m].walk.size(), r[m].searches, r[m].stops,
                       r[m].execution.collided ? ", collision: " : "", r[m].execution.what.c_str());
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back(work);
  for (auto& t : threads) t.join();

  std::printf("closed loop, %s, %.0f fps, replanning every frame:\n",
              settings.path == predmap_eval::InputPath::TopView ? "true top views"
                                                                : "through the walking camera",
              settings.fps);
  printTable("presets (gap, oncoming, crossing):", presets);
  printTable("walk (6 m hall, the grid following the robot):", hall);
  char title[160];
  std::snprintf(title, sizeof title,
                "random scenes %d..%d (%d skipped: no open-loop plan on the true top view):", first,
                first + n - 1, skipped);
  printTable(title, random);
  return 0;
}
