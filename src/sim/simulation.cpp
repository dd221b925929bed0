#include <predmap/common/error.h>
#include <predmap/sim/simulation.h>

#include <cmath>

namespace predmap {
namespace sim {

Simulation::Simulation(Scene initial, double step) : initial_(std::move(initial)), step_(step) {
  if (!(step > 0.0) || !std::isfinite(step))
    detail::throwInvalid("Simulation", "step", step, "must be finite and > 0");
}

void Simulation::stepBody(const Primitive& object, Body& b, float dt) const {
  const Motion& m = object.motion;
  Eigen::Vector2f grad;
  initial_.terrainHeight(b.p, &grad);
  // Incline: tan(theta) = |grad|. Along the surface, gravity pulls with g sin(theta) (a
  // rolling solid ball with 5/7 of it) and friction resists with mu g cos(theta); the
  // horizontal components carry one more factor cos(theta).
  const float tan_t = grad.norm();
  const float cos_t = 1.f / std::sqrt(1.f + tan_t * tan_t);
  const float sin_t = tan_t * cos_t;
  const float k = m.type == Motion::Type::Rolling ? 5.f / 7.f : 1.f;
  const Eigen::Vector2f downhill =
      tan_t > 0.f ? Eigen::Vector2f(-grad / tan_t) : Eigen::Vector2f::Zero();
  const Eigen::Vector2f a_gravity = (k * kGravity * sin_t * cos_t) * downhill;
  const float friction = m.friction * kGravity * cos_t * cos_t;
  const float speed = b.v.norm();
  if (speed == 0.f) {
    // At rest: move only if the slope beats (static = kinetic) friction.
    if (a_gravity.norm() <= friction) return;
    const Eigen::Vector2f a = a_gravity - friction * downhill;
    b.p += 0.5f * dt * dt * a;
    b.v += dt * a;
    return;
  }
  const Eigen::Vector2f dir = b.v / speed;
  const Eigen::Vector2f a = a_gravity - friction * dir;
  // Stopping within this step (friction wins along the motion): stop exactly where the
  // constant deceleration brings it to rest, never reversing.
  const float decel = -a.dot(dir);
  if (decel > 0.f && speed <= decel * dt && a_gravity.norm() <= friction) {
    b.p += dir * (speed * speed / (2.f * decel));
    b.v.setZero();
    return;
  }
  b.p += dt * b.v + 0.5f * dt * dt * a;
  b.v += dt * a;
}

void Simulation::advance(const Primitive& object, Body& b, double duration) const {
  if (object.motion.type == Motion::Type::Static) return;
  const long steps = static_cast<long>(std::floor(duration / step_ + 1e-9));
  for (long s = 0; s < steps; ++s) stepBody(object, b, static_cast<float>(step_));
  const double rest = duration - steps * step_;
  if (rest > 1e-12) stepBody(object, b, static_cast<float>(rest));
}

ObjectState Simulation::toState(const Primitive& object, const Body& b, double t) const {
  ObjectState s;
  s.stamp = t;
  if (object.motion.type == Motion::Type::Static) {
    s.position = object.position;
    return s;
  }
  s.position << b.p, initial_.terrainHeight(b.p) + object.halfHeight();
  s.velocity = b.v;
  return s;
}

ObjectState Simulation::state(std::size_t i, double t) const {
  if (i >= initial_.objects.size())
    detail::throwInvalid("Simulation::state", "object index", i, "is out of range");
  if (!(t >= 0.0) || !std::isfinite(t))
    detail::throwInvalid("Simulation::state", "t", t, "must be finite and >= 0");
  const Primitive& o = initial_.objects[i];
  Body b{o.position.head<2>(), o.motion.velocity};
  advance(o, b, t);
  return toState(o, b, t);
}

Scene Simulation::sceneAt(double t) const {
  Scene s = initial_;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectState st = state(i, t);
    s.objects[i].position = st.position;
    s.objects[i].motion.velocity = st.velocity;
  }
  return s;
}

std::vector<ObjectState> Simulation::trajectory(std::size_t i, double t0, double t1,
                                                double dt) const {
  if (!(dt > 0.0)) detail::throwInvalid("Simulation::trajectory", "dt", dt, "must be > 0");
  std::vector<ObjectState> out;
  const Primitive& o = initial_.objects.at(i);
  Body b{o.position.head<2>(), o.motion.velocity};
  advance(o, b, t0);
  const long n = static_cast<long>(std::floor((t1 - t0) / dt + 1e-9));
  for (long k = 0; k <= n; ++k) {
    if (k > 0) advance(o, b, dt);
    out.push_back(toState(o, b, t0 + k * dt));
  }
  return out;
}

}  // namespace sim
}  // namespace predmap
