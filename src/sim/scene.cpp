#include <predmap/sim/scene.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace predmap {
namespace sim {

namespace {
Primitive make(Primitive::Shape shape, const Eigen::Vector3f& position, const Eigen::Vector3f& size,
               float yaw) {
  Primitive p;
  p.shape = shape;
  p.position = position;
  p.size = size;
  p.yaw = yaw;
  return p;
}
}  // namespace

Primitive Primitive::box(const Eigen::Vector3f& position, const Eigen::Vector3f& size, float yaw) {
  return make(Shape::Box, position, size, yaw);
}
Primitive Primitive::sphere(const Eigen::Vector3f& position, float radius) {
  return make(Shape::Sphere, position, Eigen::Vector3f::Constant(radius), 0.f);
}
Primitive Primitive::cylinder(const Eigen::Vector3f& position, float radius, float height) {
  return make(Shape::Cylinder, position, Eigen::Vector3f(radius, radius, height), 0.f);
}
Primitive Primitive::ramp(const Eigen::Vector2f& centre, const Eigen::Vector3f& size, float yaw) {
  return make(Shape::Ramp, Eigen::Vector3f(centre.x(), centre.y(), 0.f), size, yaw);
}

float Primitive::halfHeight() const {
  switch (shape) {
    case Shape::Sphere: return size.x();
    case Shape::Ramp: return 0.f;
    default: return 0.5f * size.z();
  }
}

void Primitive::bounds(Eigen::Vector3f& lo, Eigen::Vector3f& hi) const {
  Eigen::Vector3f h;
  if (shape == Shape::Sphere || shape == Shape::Cylinder) {
    h = Eigen::Vector3f(size.x(), size.x(), shape == Shape::Sphere ? size.x() : 0.5f * size.z());
  } else {
    const float c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
    h = Eigen::Vector3f(0.5f * (c * size.x() + s * size.y()), 0.5f * (s * size.x() + c * size.y()),
                        0.5f * size.z());
  }
  const Eigen::Vector3f centre =
      shape == Shape::Ramp ? Eigen::Vector3f(position + Eigen::Vector3f(0, 0, 0.5f * size.z()))
                           : position;
  lo = centre - h;
  hi = centre + h;
}

float Primitive::rampHeight(const Eigen::Vector2f& xy, Eigen::Vector2f* gradient) const {
  const float c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2f rel = xy - position.head<2>();
  const float lx = c * rel.x() + s * rel.y(), ly = -s * rel.x() + c * rel.y();
  if (std::abs(lx) > 0.5f * size.x() || std::abs(ly) > 0.5f * size.y()) return -1.f;
  const float slope = size.z() / size.x();
  if (gradient) *gradient = Eigen::Vector2f(c * slope, s * slope);
  return (lx + 0.5f * size.x()) * slope;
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

// Clips the ray interval [t_near, t_far] by the half-space n.x <= d0 (in the solid's frame).
bool clip(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& n, float d0,
          float& t_near, float& t_far) {
  const float denom = n.dot(d), dist = d0 - n.dot(o);
  if (denom == 0.f) return dist >= 0.f;
  const float t = dist / denom;
  if (denom < 0.f)
    t_near = std::max(t_near, t);
  else
    t_far = std::min(t_far, t);
  return t_near <= t_far;
}

// First hit of a ray with a convex solid given as half-spaces n.x <= d0.
float intersectConvex(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f* n,
                      const float* d0, int planes, float t_min) {
  float t_near = -std::numeric_limits<float>::infinity();
  float t_far = std::numeric_limits<float>::infinity();
  for (int k = 0; k < planes; ++k)
    if (!clip(o, d, n[k], d0[k], t_near, t_far)) return -1.f;
  if (t_near > t_min) return t_near;
  return t_far > t_min ? t_far : -1.f;
}

float intersectBox(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& h,
                   float t_min) {
  const Eigen::Vector3f n[6] = {Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitX(),
                                Eigen::Vector3f::UnitY(), -Eigen::Vector3f::UnitY(),
                                Eigen::Vector3f::UnitZ(), -Eigen::Vector3f::UnitZ()};
  const float d0[6] = {h.x(), h.x(), h.y(), h.y(), h.z(), h.z()};
  return intersectConvex(o, d, n, d0, 6, t_min);
}

// The wedge in its own frame: |x| <= L/2, |y| <= W/2, z >= 0, z <= (x + L/2) * H / L.
float intersectRamp(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& size,
                    float t_min) {
  const float L = size.x(), W = size.y(), H = size.z();
  const Eigen::Vector3f n[5] = {Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitX(),
                                Eigen::Vector3f::UnitY(), -Eigen::Vector3f::UnitY(),
                                Eigen::Vector3f(-H / L, 0.f, 1.f)};
  const float d0[5] = {0.5f * L, 0.5f * L, 0.5f * W, 0.5f * W, 0.5f * H};
  const float t = intersectConvex(o, d, n, d0, 5, t_min);
  // The floor bounds the wedge from below; rays reach it only from above here.
  return (t > 0.f && o.z() + t * d.z() >= -1e-6f) ? t : -1.f;
}

float intersectCylinder(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float radius,
                        float half_height, float t_min) {
  float best = -1.f;
  auto consider = [&](float t) {
    if (t > t_min && (best < 0.f || t < best)) best = t;
  };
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
  if (d.z() != 0.f)
    for (float zc : {-half_height, half_height}) {
      const float t = (zc - o.z()) / d.z();
      const float x = o.x() + t * d.x(), y = o.y() + t * d.y();
      if (x * x + y * y <= radius * radius) consider(t);
    }
  return best;
}

}  // namespace

float Primitive::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min) const {
  const Eigen::Vector3f rel = o - position;
  switch (shape) {
    case Shape::Sphere:
      return firstRoot(d.squaredNorm(), rel.dot(d), rel.squaredNorm() - size.x() * size.x(), t_min);
    case Shape::Cylinder: return intersectCylinder(rel, d, size.x(), 0.5f * size.z(), t_min);
    case Shape::Box:
    case Shape::Ramp: {
      // Into the solid's frame: rotate by -yaw about z.
      const float cs = std::cos(yaw), sn = std::sin(yaw);
      const Eigen::Vector3f lo(cs * rel.x() + sn * rel.y(), -sn * rel.x() + cs * rel.y(), rel.z());
      const Eigen::Vector3f ld(cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y(), d.z());
      return shape == Shape::Box ? intersectBox(lo, ld, 0.5f * size, t_min)
                                 : intersectRamp(lo, ld, size, t_min);
    }
  }
  return -1.f;
}

int Scene::intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float t_max,
                     float& t) const {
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

float Scene::terrainHeight(const Eigen::Vector2f& xy, Eigen::Vector2f* gradient) const {
  float h = 0.f;
  if (gradient) gradient->setZero();
  for (const Primitive& p : objects) {
    if (p.shape != Primitive::Shape::Ramp) continue;
    Eigen::Vector2f g;
    const float hr = p.rampHeight(xy, &g);
    if (hr > h) {
      h = hr;
      if (gradient) *gradient = g;
    }
  }
  return h;
}

}  // namespace sim
}  // namespace predmap
