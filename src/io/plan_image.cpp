#include <predmap/io/plan_image.h>

#include <cmath>

namespace predmap {

RgbImage renderPlan(const PredictionMapSet& set, const Plan& plan, float foot_length, float foot_width) {
  RgbImage img = renderPredictions(set);
  const GridGeometry& g = set.geometry();
  for (const Footstep& f : plan.footsteps) {
    const Eigen::Vector2f ax(std::cos(f.yaw), std::sin(f.yaw)), ay(-ax.y(), ax.x());
    const std::uint8_t colour[3] = {static_cast<std::uint8_t>(f.foot == Foot::Left ? 230 : 255),
                                    static_cast<std::uint8_t>(f.foot == Foot::Left ? 40 : 255),
                                    static_cast<std::uint8_t>(f.foot == Foot::Left ? 230 : 255)};
    for (float u = -0.5f * foot_length; u <= 0.5f * foot_length; u += 0.5f * g.resolution())
      for (float v = -0.5f * foot_width; v <= 0.5f * foot_width; v += 0.5f * g.resolution()) {
        Index i;
        if (!g.index(Position(f.x, f.y) + u * ax + v * ay, i)) continue;
        std::uint8_t* p = img.rgb.data() + 3 * (static_cast<std::size_t>(g.rows() - 1 - i.x()) * img.width + i.y());
        p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
      }
  }
  return img;
}

}  // namespace predmap
