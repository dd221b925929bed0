#pragma once
/// \file scene.h
/// \brief The simulator's scene model: a floor at z = 0 and solid primitives on it, with
/// exact ray intersection for the virtual depth camera.

#include <Eigen/Core>

#include <vector>

namespace predmap {
namespace sim {

/// A solid primitive. position is its centre in the map frame (for a box or cylinder the
/// centre of its volume, so a box resting on the floor has position.z = size.z / 2).
struct Primitive {
  enum class Shape { Box, Sphere, Cylinder };
  Shape shape = Shape::Box;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  /// Box: full extents (x, y, z) in its own frame. Sphere: radius in x. Cylinder (vertical
  /// axis): radius in x, height in z.
  Eigen::Vector3f size = Eigen::Vector3f::Ones();
  /// Rotation about the vertical axis, radians (boxes only; spheres and cylinders ignore it).
  float yaw = 0.f;

  static Primitive box(const Eigen::Vector3f& position, const Eigen::Vector3f& size,
                       float yaw = 0.f);
  static Primitive sphere(const Eigen::Vector3f& position, float radius);
  static Primitive cylinder(const Eigen::Vector3f& position, float radius, float height);

  /// Distance along the ray o + t*d (d need not be unit) to the first hit with t > t_min, or
  /// a negative value for no hit.
  float intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min) const;
};

/// A scene: an optional infinite floor at z = 0 and a list of primitives.
struct Scene {
  bool floor = true;
  std::vector<Primitive> objects;

  /// Id of what the ray hits first: 0 = floor, i + 1 = objects[i], -1 = nothing. t receives
  /// the ray parameter of the hit.
  int intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                float t_max, float& t) const;
};

}  // namespace sim
}  // namespace predmap
