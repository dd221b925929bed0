#include <predmap/io/plan_image.h>

#include <predmap/planning/foothold.h>

namespace predmap {

RgbImage renderPlan(const PredictionMapSet& set, const Plan& plan, const RobotModel& robot) {
  RgbImage img = renderPredictions(set);
  const GridGeometry& g = set.geometry();
  for (const Footstep& f : plan.footsteps) {
    const std::uint8_t colour[3] = {static_cast<std::uint8_t>(f.foot == Foot::Left ? 230 : 255),
                                    static_cast<std::uint8_t>(f.foot == Foot::Left ? 40 : 255),
                                    static_cast<std::uint8_t>(f.foot == Foot::Left ? 230 : 255)};
    // The cells under the sole (one pixel per cell, row 0 at the image's bottom).
    forEachCellIn(g, Sole(Position(f.x, f.y), f.yaw, robot), [&](const Index& i) {
      std::uint8_t* p =
          img.rgb.data() + 3 * (static_cast<std::size_t>(g.rows() - 1 - i.row) * img.width + i.col);
      p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
    });
  }
  return img;
}

}  // namespace predmap
