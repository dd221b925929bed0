// Planner statistics over random scenarios: for each seed, observe the scene for 1 s (the
// pipeline at 30 fps on true top views, or with --camera on the simulated head camera's
// 640 x 480 clouds with noise 0.002 z^2 and the online global map), plan the 3 m walk with
// the static and the prediction planner, and play both plans against the simulator's truth.
// Through the camera the robot's feet are taken as given (planFromFeet: a head camera does
// not see them); on top views they must stand on seen footholds, as in the paper.
// Usage: predmap_eval_planning [N = 500] [FIRST_SEED = 1] [--camera] [--early-stop F]
// (--early-stop: PredictionMapBuilder::Parameters::early_stop_sigmas, the library's 2 if left out)
#include <predmap/sim/execution.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "eval/camera_path.h"
#include "planning/planning_helpers.h"

using namespace predmap;

namespace {

PredictionMapSet::ConstPtr observeThroughCamera(const sim::Scenario& sc, double t0,
                                                const PipelineConfig& config) {
  predmap_eval::ScenarioRun run(sc, predmap_eval::InputPath::Camera, 0.002f, config);
  PredictionMapSet::ConstPtr set;
  for (int f = 0; f / 30.0 <= t0 + 1e-9; ++f)
    set = run.step(f / 30.0, static_cast<std::uint32_t>(f + 1));
  return set;
}

// The walking task from the feet either side of its start pose.
Plan planFromTaskFeet(FootstepPlanner& planner, const PredictionMapSet::ConstPtr& set,
                      const FootstepPlanner::Parameters& p) {
  const auto [left, right] =
      FootstepPlanner::feetAt(predmap_test::taskStart(), p.robot.stance_width, NAN);
  return planner.planFromFeet(set, left, right, predmap_test::taskGoal(), set->stamp());
}

}  // namespace

int main(int argc, char** argv) {
  bool camera = false;
  PipelineConfig config;
  std::vector<const char*> numbers;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--camera")) {
      camera = true;
    } else if (!std::strcmp(argv[i], "--early-stop") && i + 1 < argc) {
      config.prediction.early_stop_sigmas = std::strtof(argv[++i], nullptr);
    } else {
      numbers.push_back(argv[i]);
    }
  }
  const int n = numbers.size() > 0 ? std::atoi(numbers[0]) : 500;
  const int first = numbers.size() > 1 ? std::atoi(numbers[1]) : 1;
  if (n <= 0 || numbers.size() > 2) {
    std::fprintf(stderr, "usage: %s [N > 0] [FIRST_SEED] [--camera] [--early-stop F]\n", argv[0]);
    return 2;
  }
  struct Stats {
    int found = 0, collided = 0, succeeded = 0;
    long expansions = 0;
    double ms = 0;
    std::vector<double> costs;
  } st, pr;
  int valid = 0, invalid = 0;
  std::vector<double> ratio;
  for (int seed = first; seed < first + n; ++seed) {
    const sim::Scenario sc = sim::randomScenario(static_cast<std::uint32_t>(seed));
    const auto top = predmap_test::observe(sc, 1.0, config);
    const auto set = camera ? observeThroughCamera(sc, 1.0, config) : top;
    double costs[2] = {0, 0};
    bool ok[2] = {false, false}, skip = false;
    for (int m = 0; m < 2; ++m) {
      FootstepPlanner::Parameters p;
      p.mode = m == 0 ? FootstepPlanner::Mode::Static : FootstepPlanner::Mode::Prediction;
      p.initial_weight = p.heuristic_weight = 6.f;  // one greedy pass, bounded by expansions
      p.time_budget_ms = 1e6;
      p.max_expansions = 30000;
      FootstepPlanner planner(p);
      // The same tasks on both paths: an object on the start or the goal in the true top
      // view is not a walking task; through the camera a goal that is not seen as a
      // foothold (a shadow) is a task without a plan.
      const Plan plan =
          camera ? planFromTaskFeet(planner, set, p)
                 : planner.plan(top, predmap_test::taskStart(), predmap_test::taskGoal());
      if (m == 0) {
        const Plan truth =
            camera ? planner.plan(top, predmap_test::taskStart(), predmap_test::taskGoal()) : plan;
        if (truth.status == Plan::Status::StartNotFoothold ||
            truth.status == Plan::Status::GoalNotFoothold) {
          skip = true;
          break;
        }
      }
      Stats& s = m == 0 ? st : pr;
      s.expansions += plan.expansions;
      s.ms += plan.planning_ms;
      if (!plan.found()) continue;
      ++s.found;
      const sim::ExecutionResult exec = sim::executePlan(sc.scene, plan.footsteps, p.robot);
      const bool hit = exec.collided;
      if (hit && std::getenv("PREDMAP_EVAL_VERBOSE"))
        std::fprintf(stderr, "seed %d %s: %s at %.2f s (step %d)\n", seed,
                     m == 0 ? "static" : "prediction", exec.what.c_str(), exec.time, exec.step);
      s.collided += hit;
      s.succeeded += !hit;
      costs[m] = plan.cost;
      ok[m] = true;
    }
    if (skip) {
      ++invalid;
      continue;
    }
    ++valid;
    if (ok[0] && ok[1]) ratio.push_back(costs[1] / costs[0]);
  }
  double mean_ratio = 0;
  for (double r : ratio) mean_ratio += r / ratio.size();
  std::printf(
      "random scenarios %d..%d, %s: %d walking tasks (%d skipped: an object on the start or "
      "goal)\n",
      first, first + n - 1, camera ? "through the camera" : "top views", valid, invalid);
  std::printf(
      "| planner | plans found | collisions in execution | collision rate (of plans) | success "
      "(found, no collision) | mean expansions | mean planning ms "
      "|\n|---|---|---|---|---|---|---|\n");
  for (const auto& [name, s] : {std::pair<const char*, Stats&>{"static", st}, {"prediction", pr}})
    std::printf("| %s | %d / %d | %d | %.1f%% | %.1f%% | %.0f | %.1f |\n", name, s.found, valid,
                s.collided, s.found ? 100.0 * s.collided / s.found : 0.0,
                valid ? 100.0 * s.succeeded / valid : 0.0,
                valid ? double(s.expansions) / valid : 0.0, valid ? s.ms / valid : 0.0);
  std::printf("path cost ratio prediction / static (both found, %zu tasks): mean %.3f\n",
              ratio.size(), mean_ratio);
  return 0;
}
