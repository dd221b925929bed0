#pragma once
// Prediction maps of a scenario after observing it, for the planner's tests, benchmarks and
// evaluation: the pipeline runs on the true top views at 30 fps from t = 0 to t0.
#include <predmap/pipeline/pipeline.h>
#include <predmap/planning/footstep_planner.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

namespace predmap_test {

inline predmap::PredictionMapSet::ConstPtr observe(
    const predmap::sim::Scenario& sc, double t0,
    const predmap::PipelineConfig& base = predmap::PipelineConfig()) {
  predmap::PipelineConfig c = base;
  c.grid = sc.grid;
  predmap::Pipeline pipeline(c);
  const predmap::sim::Simulation sim(sc.scene);
  predmap::PredictionMapSet::ConstPtr set;
  for (int f = 0; f / 30.0 <= t0 + 1e-9; ++f)
    set = pipeline.update(predmap::sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights,
                          f / 30.0);
  return set;
}

/// The walking task inside the grid: from just inside its near edge, 3 m along +x.
inline predmap::RobotPose taskStart() { return {0.65f, 0.f, 0.f}; }
inline predmap::RobotPose taskGoal() { return {3.65f, 0.f, 0.f}; }

}  // namespace predmap_test
