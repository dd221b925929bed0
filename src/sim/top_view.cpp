#include <predmap/common/error.h>
#include <predmap/sim/top_view.h>

#include <cmath>
#include <random>

namespace predmap {
namespace sim {

TopView renderTopView(const Scene& scene, const GridGeometry& grid, float height_noise,
                      std::uint32_t seed) {
  if (!(height_noise >= 0.f) || !std::isfinite(height_noise))
    detail::throwInvalid("renderTopView", "height_noise", height_noise, "must be finite and >= 0");
  TopView v{HeightGrid(grid), LabelGrid(grid, 0u), MaskGrid(grid, 0)};
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss(0.f, height_noise > 0.f ? height_noise : 1.f);
  // Start above everything in the scene.
  float top = 1.f;
  for (const Primitive& p : scene.objects) {
    Eigen::Vector3f lo, hi;
    p.bounds(lo, hi);
    top = std::max(top, hi.z() + 1.f);
  }
  const Eigen::Vector3f down(0.f, 0.f, -1.f);
  for (int r = 0; r < grid.rows(); ++r)
    for (int c = 0; c < grid.cols(); ++c) {
      const Position xy = grid.cellCentre(Index(r, c));
      float t = 0.f;
      const int id = scene.intersect(Eigen::Vector3f(xy.x(), xy.y(), top), down, 0.f,
                                     std::numeric_limits<float>::max(), t);
      if (id < 0) continue;  // no floor and nothing below: unknown
      float h = top - t;
      if (height_noise > 0.f) h += gauss(rng);
      v.heights(r, c) = h;
      v.labels(r, c) = static_cast<std::uint32_t>(id);
      v.planar(r, c) = id == 0 || scene.objects[id - 1].planarTop();
    }
  return v;
}

}  // namespace sim
}  // namespace predmap
