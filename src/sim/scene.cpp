#include <predmap/sim/scene.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace predmap {
namespace sim {

Primitive Primitive::box(const Eigen::Vector3f& position, const Eigen::Vector3f& size,
                         float yaw) {
  Primitive p;
  p.shape = Shape::Box;
  p.position = position;
  p.size = size;
  p.yaw = yaw;
  return p;
}

Primitive Primitive::sphere(const Eigen::Vector3f& position, float radius) {
  Primitive p;
  p.shape = Shape::Sphere;
  p.position = position;
  p.size = Eigen::Vector3f(radius, radius, radius);
  return p;
}

Primitive Primitive::cylinder(const Eigen::Vector3f& position, float radius, float height) {
  Primitive p;
  p.shape = Shape::Cylinder;
  p.position = position;
  p.size = Eigen::Vector3f(radius, radius, height);
  return p;
}

namespace {

// Smallest root t > t_min of a t^2 + 2 b t + c = 0, or -1.
float firstRoot(float a, float b, float c, float t_min) {
  const float disc = b * b - a * c;
  if (disc < 0.f || a <= 0.f) return -1.f;
  const float s = std::sqrt(disc);
  const float t0 = (-b - s) / a;
  if (t0 > t_min) return t0;
  const float t1 = (-b + s) / a;
  return t1 > t_min ? t1 : -1.f;
}

// Slab test against the axis-aligned box |x| <= h in the box's own frame.
float intersectBox(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                   const Eigen::Vector3f& h, float t_min) {
  float t_near = -std::numeric_limits<float>::infinity();
  float t_far = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.f) {
      if (std::abs(o[k]) > h[k]) return -1.f;
      continue;
    }
    const float inv = 1.f / d[k];
    float t0 = (-h[k] - o[k]) * inv, t1 = (h[k] - o[k]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far) return -1.f;
  if (t_near > t_min) return t_near;
  return t_far > t_min ? t_far : -1.f;
}

float intersectCylinder(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float radius,
                        float half_height, float t_min) {
  float best = -1.f;
  auto consider = [&](float t) {
    if (t > t_min && (best < 0.f || t < best)) best = t;
  };
  // Side wall: roots of |o_xy + t d_xy|^2 = r^2 whose z lies within the height.
  const float a = d.x() * d.x() + d.y() * d.y();
  if (a > 0.f) {
    const float b = o.x() * d.x() + o.y() * d.y();
    const float c = o.x() * o.x() + o.y() * o.y() - radius * radius;
    const float disc = b * b - a * c;
    if (disc >= 0.f) {
      const float s = std::sqrt(disc);
      for (float t : {(-b - s) / a, (-b + s) / a})
        if (std::abs(o.z() + t * d.z()) <= half_height) consider(t);
    }
  }
  // Caps.
  if (d.z() != 0.f)
    for (float zc : {-half_height, half_height}) {
      const float t = (zc - o.z()) / d.z();
      const float x = o.x() + t * d.x(), y = o.y() + t * d.y();
      if (x * x + y * y <= radius * radius) consider(t);
    }
  return best;
}

}  // namespace

float Primitive::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                           float t_min) const {
  const Eigen::Vector3f rel = o - position;
  switch (shape) {
    case Shape::Sphere:
      return firstRoot(d.squaredNorm(), rel.dot(d), rel.squaredNorm() - size.x() * size.x(),
                       t_min);
    case Shape::Cylinder:
      return intersectCylinder(rel, d, size.x(), 0.5f * size.z(), t_min);
    case Shape::Box: {
      // Into the box frame: rotate by -yaw about z.
      const float cs = std::cos(yaw), sn = std::sin(yaw);
      const Eigen::Vector3f lo(cs * rel.x() + sn * rel.y(), -sn * rel.x() + cs * rel.y(), rel.z());
      const Eigen::Vector3f ld(cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y(), d.z());
      return intersectBox(lo, ld, 0.5f * size, t_min);
    }
  }
  return -1.f;
}

int Scene::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                     float t_max, float& t) const {
  int id = -1;
  t = t_max;
  if (floor && d.z() < 0.f) {
    const float tf = -o.z() / d.z();
    if (tf > t_min && tf < t) {
      t = tf;
      id = 0;
    }
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const float ti = objects[i].intersect(o, d, t_min);
    if (ti > 0.f && ti < t) {
      t = ti;
      id = static_cast<int>(i) + 1;
    }
  }
  return id;
}

}  // namespace sim
}  // namespace predmap
