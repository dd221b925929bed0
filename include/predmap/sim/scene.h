#pragma once
/// \file scene.h
/// \brief The simulator's scene model: a floor at z = 0, ramps, and solid primitives
/// (boxes, spheres, cylinders), each static or moving, with exact ray intersection.

#include <Eigen/Core>

#include <vector>

namespace predmap {
namespace sim {

/// How a primitive moves. Motion is planar (on the floor and ramps); objects stay upright
/// and pass through each other (scenarios are laid out so that they do not meet).
struct Motion {
  enum class Type {
    Static,   ///< never moves
    Sliding,  ///< a box sliding with kinetic friction: deceleration mu*g*cos(slope)
    Rolling,  ///< a solid ball rolling: small rolling resistance, (5/7) g sin(slope) downhill
  };
  Type type = Type::Static;
  /// Initial horizontal velocity, m/s.
  Eigen::Vector2f velocity = Eigen::Vector2f::Zero();
  /// Sliding: kinetic friction coefficient mu. Rolling: rolling-resistance coefficient.
  float friction = 0.f;

  static Motion sliding(const Eigen::Vector2f& v, float mu) { return {Type::Sliding, v, mu}; }
  static Motion rolling(const Eigen::Vector2f& v, float c_rr) { return {Type::Rolling, v, c_rr}; }
};

/// A solid primitive. position is its centre in the map frame (for a box or cylinder the
/// centre of its volume, so a box resting on the floor has position.z = size.z / 2).
struct Primitive {
  enum class Shape {
    Box,       ///< size = full extents in its own (yawed) frame
    Sphere,    ///< size.x = radius
    Cylinder,  ///< vertical axis; size.x = radius, size.z = height
    Ramp,      ///< a wedge on the floor: footprint size.x by size.y (yawed), rising along its
               ///< own +x from 0 to size.z; position is the footprint centre at z = 0
  };
  Shape shape = Shape::Box;
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f size = Eigen::Vector3f::Ones();
  /// Rotation about the vertical axis, radians (boxes and ramps).
  float yaw = 0.f;
  Motion motion;

  static Primitive box(const Eigen::Vector3f& position, const Eigen::Vector3f& size,
                       float yaw = 0.f);
  static Primitive sphere(const Eigen::Vector3f& position, float radius);
  static Primitive cylinder(const Eigen::Vector3f& position, float radius, float height);
  static Primitive ramp(const Eigen::Vector2f& centre, const Eigen::Vector3f& size, float yaw);

  /// Distance along the ray o + t*d (d need not be unit) to the first hit with t > t_min, or
  /// a negative value for no hit.
  float intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min) const;
  /// Whether the surface seen from above is a plane (all but spheres).
  bool planarTop() const { return shape != Shape::Sphere; }
  /// Half extent of the object's height (the offset from its support to position.z).
  float halfHeight() const;
  /// Axis-aligned bounds of the solid.
  void bounds(Eigen::Vector3f& lo, Eigen::Vector3f& hi) const;
  /// For a ramp: the height of its top surface at (x, y), or a negative value outside its
  /// footprint; also its gradient there.
  float rampHeight(const Eigen::Vector2f& xy, Eigen::Vector2f* gradient = nullptr) const;
};

/// A scene: an optional infinite floor at z = 0 and a list of primitives.
struct Scene {
  bool floor = true;
  std::vector<Primitive> objects;

  /// Id of what the ray hits first: 0 = floor, i + 1 = objects[i], -1 = nothing. t receives
  /// the ray parameter of the hit.
  int intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max,
                float& t) const;
  /// Height of the supporting terrain (floor and ramps) at (x, y), and its gradient.
  float terrainHeight(const Eigen::Vector2f& xy, Eigen::Vector2f* gradient = nullptr) const;
};

}  // namespace sim
}  // namespace predmap
