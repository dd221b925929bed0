// Planner statistics over random scenarios: for each seed, observe the scene for 1 s (the
// pipeline on true top views at 30 fps), plan the 3 m walk with the static and the
// prediction planner, and play both plans against the simulator's truth.
// Usage: predmap_eval_planning [N = 500] [FIRST_SEED = 1]
#include <predmap/sim/execution.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "planning/planning_helpers.h"

using namespace predmap;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 500;
  const int first = argc > 2 ? std::atoi(argv[2]) : 1;
  if (n <= 0) {
    std::fprintf(stderr, "usage: %s [N > 0] [FIRST_SEED]\n", argv[0]);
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
    const auto set = predmap_test::observe(sc, 1.0);
    double costs[2] = {0, 0};
    bool ok[2] = {false, false}, skip = false;
    for (int m = 0; m < 2; ++m) {
      FootstepPlanner::Parameters p;
      p.mode = m == 0 ? FootstepPlanner::Mode::Static : FootstepPlanner::Mode::Prediction;
      p.initial_weight = p.heuristic_weight = 6.f;  // one greedy pass, bounded by expansions
      p.time_budget_ms = 1e6;
      p.max_expansions = 30000;
      const Plan plan = FootstepPlanner(p).plan(set, predmap_test::taskStart(), predmap_test::taskGoal());
      if (plan.status == Plan::Status::StartNotFoothold || plan.status == Plan::Status::GoalNotFoothold) {
        skip = true;  // an object on the start or the goal: not a walking task
        break;
      }
      Stats& s = m == 0 ? st : pr;
      s.expansions += plan.expansions;
      s.ms += plan.planning_ms;
      if (!plan.found()) continue;
      ++s.found;
      const sim::ExecutionResult exec = sim::executePlan(sc.scene, plan.footsteps, p);
      const bool hit = exec.collided;
      if (hit && std::getenv("PREDMAP_EVAL_VERBOSE"))
        std::fprintf(stderr, "seed %d %s: %s at %.2f s (step %d)\n", seed, m == 0 ? "static" : "prediction",
                     exec.what.c_str(), exec.time, exec.step);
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
  std::printf("random scenarios %d..%d: %d walking tasks (%d skipped: an object on the start or goal)\n", first,
              first + n - 1, valid, invalid);
  std::printf("| planner | plans found | collisions in execution | collision rate (of plans) | success (found, no collision) | mean expansions | mean planning ms |\n|---|---|---|---|---|---|---|\n");
  for (const auto& [name, s] : {std::pair<const char*, Stats&>{"static", st}, {"prediction", pr}})
    std::printf("| %s | %d / %d | %d | %.1f%% | %.1f%% | %.0f | %.1f |\n", name, s.found, valid, s.collided,
                s.found ? 100.0 * s.collided / s.found : 0.0, valid ? 100.0 * s.succeeded / valid : 0.0,
                valid ? double(s.expansions) / valid : 0.0, valid ? s.ms / valid : 0.0);
  std::printf("path cost ratio prediction / static (both found, %zu tasks): mean %.3f\n", ratio.size(), mean_ratio);
  return 0;
}
