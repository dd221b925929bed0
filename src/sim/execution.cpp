#include <predmap/grid/oriented_rectangle.h>
#include <predmap/sim/execution.h>
#include <predmap/sim/simulation.h>

#include <cmath>

namespace predmap {
namespace sim {

bool footprintContains(const Primitive& o, const Eigen::Vector2f& p) {
  const Eigen::Vector2f d = p - o.position.head<2>();
  switch (o.shape) {
    case Primitive::Shape::Sphere:
    case Primitive::Shape::Cylinder: return d.norm() <= o.size.x();
    case Primitive::Shape::Box:
      return OrientedRectangle{o.position.head<2>(), o.yaw, o.size.x(), o.size.y()}.contains(p);
    default: return false;  // ramps are terrain
  }
}

namespace {

// The truth is continuous (the scene's shapes), not a grid: a sole is sampled as points at
// most this far apart, its edges included.
constexpr float kSoleSpacing = 0.02f;  // m

std::vector<Eigen::Vector2f> footPoints(const Eigen::Vector2f& c, float yaw, float length,
                                        float width) {
  std::vector<Eigen::Vector2f> pts;
  const Eigen::Vector2f ax(std::cos(yaw), std::sin(yaw)), ay(-ax.y(), ax.x());
  const int nl = static_cast<int>(std::ceil(length / kSoleSpacing));
  const int nw = static_cast<int>(std::ceil(width / kSoleSpacing));
  for (int i = 0; i <= nl; ++i)
    for (int j = 0; j <= nw; ++j)
      pts.push_back(c + (length * (static_cast<float>(i) / nl - 0.5f)) * ax +
                    (width * (static_cast<float>(j) / nw - 0.5f)) * ay);
  return pts;
}

}  // namespace

ExecutionResult executePlan(const Scene& scene, const std::vector<Footstep>& steps,
                            const RobotModel& robot) {
  ExecutionResult result;
  const Simulation sim(scene);
  // The scene at time t; an object at rest (a box that has slid to a stop) counts as
  // static from then on: it can be stepped over or onto like any other.
  const auto objectAt = [&](double t) {
    Scene s = scene;
    for (std::size_t i = 0; i < s.objects.size(); ++i)
      if (s.objects[i].motion.type != Motion::Type::Static) {
        const ObjectState state = sim.state(i, t);
        s.objects[i].position = state.position;
        if (state.velocity.norm() < 1e-3f) s.objects[i].motion.type = Motion::Type::Static;
      }
    return s;
  };
  const auto name = [&](const Scene& now, std::size_t i) {
    return std::string(now.objects[i].motion.type == Motion::Type::Static ? "static" : "moving") +
           " object " + std::to_string(i);
  };
  // The previous and the next placement of the same foot (a replanned walk need not
  // alternate feet nor step at a steady rate).
  const auto sameFoot = [&](std::size_t k, int dir) -> std::ptrdiff_t {
    for (auto j = static_cast<std::ptrdiff_t>(k) + dir;
         j >= 0 && j < static_cast<std::ptrdiff_t>(steps.size()); j += dir)
      if (steps[j].foot == steps[k].foot) return j;
    return -1;
  };
  for (std::size_t k = 2; k < steps.size(); ++k) {
    const Footstep& to = steps[k];
    const std::ptrdiff_t prev = sameFoot(k, -1), next = sameFoot(k, +1);
    const Footstep& from = prev >= 0 ? steps[prev] : steps[k - 2];
    // The landing, and the foot standing until it lifts again, or (the last placement of
    // the foot) until the other foot has swung.
    const double until =
        next >= 0 ? steps[next].time - robot.step_duration : to.time + robot.step_duration;
    for (double t = to.time; t <= until + 1e-9; t += 0.05) {
      const Scene at = objectAt(t);
      for (const auto& p : footPoints({to.x, to.y}, to.yaw, robot.foot_length, robot.foot_width))
        for (std::size_t i = 0; i < at.objects.size(); ++i) {
          const Primitive& o = at.objects[i];
          if (!footprintContains(o, p)) continue;
          const bool moving = o.motion.type != Motion::Type::Static;
          const float top = o.position.z() + o.halfHeight();
          if (moving || std::abs(top - to.z) > 0.03f) {
            result = {true, static_cast<int>(k), t, "foothold on " + name(at, i)};
            return result;
          }
        }
    }
    // The swing, during the step before the landing.
    const float clearance = std::max(from.z, to.z) + robot.max_step_height;
    const int samples = std::max(2, static_cast<int>(std::ceil(robot.step_duration / 0.05)));
    for (int s = 0; s <= samples; ++s) {
      const float f = static_cast<float>(s) / samples;
      const double t = to.time - robot.step_duration + f * robot.step_duration;
      const Scene now = objectAt(t);
      const Eigen::Vector2f c =
          Eigen::Vector2f(from.x, from.y) + f * Eigen::Vector2f(to.x - from.x, to.y - from.y);
      const float yaw =
          from.yaw + f * std::atan2(std::sin(to.yaw - from.yaw), std::cos(to.yaw - from.yaw));
      for (const auto& p : footPoints(c, yaw, robot.foot_length, robot.foot_width))
        for (std::size_t i = 0; i < now.objects.size(); ++i) {
          const Primitive& o = now.objects[i];
          if (!footprintContains(o, p)) continue;
          const bool moving = o.motion.type != Motion::Type::Static;
          if (moving || o.position.z() + o.halfHeight() > clearance) {
            result = {true, static_cast<int>(k), t, "swing through " + name(now, i)};
            return result;
          }
        }
    }
  }
  return result;
}

}  // namespace sim
}  // namespace predmap
