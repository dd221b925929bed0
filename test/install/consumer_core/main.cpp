// A planner-only outside project: a height grid made by hand (a floor with a box in the
// middle), segmented, turned into prediction maps and planned over, with predmap::core alone.
#include <predmap/planning/footstep_planner.h>
#include <predmap/prediction/prediction_map_builder.h>
#include <predmap/segmentation/grid_normals.h>
#include <predmap/segmentation/planar_segmentation.h>

#include <cmath>
#include <iostream>

int main() {
  using namespace predmap;
  HeightGrid grid(GridGeometry(Position(0.f, -1.f), 0.02f, 100, 200), 0.f);
  for (int r = 40; r < 60; ++r)
    for (int c = 90; c < 110; ++c) grid(r, c) = 0.3f;  // a 0.4 m box at x = 2 m
  NormalGrid normals;
  GridNormals().compute(grid, normals);
  SegmentationResult seg;
  PlanarSegmentation().segment(grid, normals, seg);
  auto maps = std::make_shared<PredictionMapSet>();
  PredictionMapBuilder().build(grid, seg, {}, nullptr, 0.0, *maps);
  const Plan plan =
      FootstepPlanner().plan(maps, RobotPose{0.5f, 0.f, 0.f}, RobotPose{3.5f, 0.f, 0.f});
  if (!plan.found()) {
    std::cout << "consumer_core: no plan: " << plan.reason << "\n";
    return 1;
  }
  for (const Footstep& f : plan.footsteps) {
    if (std::abs(f.x - 2.f) < 0.2f && std::abs(f.y) < 0.2f) {
      std::cout << "consumer_core: a footstep on the 0.3 m box at " << f.x << " " << f.y << "\n";
      return 1;
    }
  }
  const Footstep& last = plan.footsteps.back();
  if (std::abs(last.x - 3.5f) > 0.2f) {
    std::cout << "consumer_core: the plan ends at x = " << last.x << ", not at the goal\n";
    return 1;
  }
  std::cout << "consumer_core ok: " << plan.footsteps.size() << " footsteps\n";
  return 0;
}
