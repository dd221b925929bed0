#pragma once
/// \file simulation.h
/// \brief Deterministic planar physics of a Scene's moving objects: boxes sliding with
/// kinetic friction, balls rolling with small rolling resistance, both accelerated or
/// decelerated by ramps.

#include <predmap/sim/scene.h>

#include <vector>

namespace predmap {
namespace sim {

/// The state of one object at one time.
struct ObjectState {
  double stamp = 0.0;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector2f velocity = Eigen::Vector2f::Zero();
};

/// Integrates each object's motion from t = 0 in fixed steps (default 1 ms), so any query
/// is a pure function of the scene and t. On flat ground the step is exact: a sliding box
/// stops at v^2 / (2 mu g) and never moves backwards. The z of a moving object follows the
/// terrain (floor and ramps) under its centre.
class Simulation {
public:
  static constexpr float kGravity = 9.81f;

  explicit Simulation(Scene initial, double step = 1e-3);

  const Scene& initial() const { return initial_; }
  /// State of object i at time t >= 0.
  ObjectState state(std::size_t i, double t) const;
  /// The whole scene with every object where it is at time t.
  Scene sceneAt(double t) const;
  /// States of object i at t0, t0 + dt, ... up to t1 (inclusive within rounding).
  std::vector<ObjectState> trajectory(std::size_t i, double t0, double t1, double dt) const;

private:
  struct Body {
    Eigen::Vector2f p, v;
  };
  void advance(const Primitive& object, Body& b, double duration) const;
  void stepBody(const Primitive& object, Body& b, float dt) const;
  ObjectState toState(const Primitive& object, const Body& b, double t) const;

  Scene initial_;
  double step_;
};

}  // namespace sim
}  // namespace predmap
