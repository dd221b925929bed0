#pragma once
/// \file footstep_heuristic.h
/// \brief FootstepHeuristic: the planner's estimate of the steps left to the goal, from a
/// 2D shortest-path distance over the cells a foot can stand on or pass over.
#include <predmap/planning/footstep.h>
#include <predmap/prediction/prediction_map_set.h>

#include <vector>

namespace predmap {

/// A 2D shortest-path distance from the goal (Dial's algorithm on a 5-7 chamfer metric)
/// over the base map, in steps: metres, less the slack of the goal test, divided by the
/// longest reach of a step and by the metric's worst excess over the Euclidean distance.
/// Cells that cannot reach the goal are infinitely far (the search prunes them at once).
/// Walls: known cells more than max_step_height above their lowest known neighbour (the
/// rims of tall obstacles; unknown cells pass, so that it stays optimistic) and the
/// dynamic objects of the current map (static mode) or of the last map (prediction mode:
/// objects predicted to come to rest). The search is weighted anyway, so the latter trades
/// admissibility for guidance.
class FootstepHeuristic {
public:
  /// For the goal on maps; reach: the farthest one step moves the stance foot, m; slack:
  /// how far from the goal a foot may be when the goal test passes, m. The distance field's
  /// storage is kept between calls.
  void build(const PredictionMapSet& maps, const RobotPose& goal, float max_step_height,
             bool predict, float reach, float slack);
  /// Steps from f to the goal (lower bound up to the walls above); +inf if cut off or
  /// outside the map.
  float steps(const Footstep& f) const;
  /// Metres along the metric from cell offset i to the goal (+inf if cut off).
  float metres(std::size_t i) const { return metres_[i]; }

private:
  void markWalls(const PredictionMapSet& maps, float max_step_height, bool predict);
  void openGoalBasin(const Index& goal);

  GridGeometry geometry_;
  float reach_ = 1.f, slack_ = 0.f;
  std::vector<std::uint8_t> wall_;
  std::vector<float> metres_;
  std::vector<float> row_min_;      // markWalls()' scratch
  std::vector<std::uint8_t> open_;  // build()'s scratch on the padded grid: not a wall
  std::vector<int> dist_;           // ... and the distances there, 1/5 cell
};

}  // namespace predmap
