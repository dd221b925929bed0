#pragma once
/// \file oriented_rectangle.h
/// \brief The cells under an oriented rectangle (a foot's sole): the one cell-walking
/// primitive the foothold checks, the planner's clearance checks and the plan images use.
#include <predmap/grid/grid_geometry.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

namespace predmap {

/// A rectangle on the floor: its centre, the direction of its length (yaw, rad, from the
/// map's +x), and its length and width (m).
struct OrientedRectangle {
  Position centre = Position::Zero();
  float yaw = 0.f;
  float length = 0.f, width = 0.f;

  /// The same rectangle, each side moved out by margin (in by -margin; never below 0).
  OrientedRectangle grown(float margin) const {
    return {centre, yaw, std::max(0.f, length + 2.f * margin), std::max(0.f, width + 2.f * margin)};
  }
  /// The four corners, counter-clockwise from the back right one.
  std::array<Position, 4> corners() const {
    const Position u = 0.5f * length * Position(std::cos(yaw), std::sin(yaw));
    const Position v = 0.5f * width * Position(-std::sin(yaw), std::cos(yaw));
    return {centre - u - v, centre + u - v, centre + u + v, centre - u + v};
  }
  /// Whether p lies inside (or on the border).
  bool contains(const Position& p) const {
    const Position d = p - centre;
    const float c = std::cos(yaw), s = std::sin(yaw);
    return std::abs(c * d.x() + s * d.y()) <= 0.5f * length &&
           std::abs(-s * d.x() + c * d.y()) <= 0.5f * width;
  }
  /// Whether all four corners lie in g (so the whole rectangle does: g is convex).
  bool insideOf(const GridGeometry& g) const {
    Index unused;
    for (const Position& p : corners())
      if (!g.index(p, unused)) return false;
    return true;
  }
};

namespace detail {

/// lo <= a dx + b dy <= hi, for (dx, dy) measured from an anchor point: a rectangle is two
/// of them, a convex polygon one per edge with lo = -infinity.
struct Slab {
  float a, b, lo, hi;
};

/// The walk behind forEachCellIn and forEachCellInHull: per row whose centre lies in
/// [y_lo, y_hi] (map frame), the interval of columns whose cell centres lie in every slab,
/// as span(row, first_col, last_col) (a bool result false stops the walk). Each slab is
/// linear in x for the row's y, so it bounds an x interval: O(rows), no test per cell.
/// Returns the cells in the spans visited.
template <typename Span>
int forEachRowSpan(const GridGeometry& g, const Position& anchor, const Slab* slabs, int n,
                   float y_lo, float y_hi, Span&& span) {
  const float res = g.resolution();
  // Rows and columns are clamped to the grid in float before any int cast (a huge area
  // must not overflow).
  const float last_row = static_cast<float>(g.rows() - 1),
              last_col = static_cast<float>(g.cols() - 1);
  const float r_lo =
      std::clamp(std::ceil((y_lo - g.origin().y()) / res - 0.5f), 0.f, last_row + 1.f);
  const float r_hi = std::min(last_row, std::floor((y_hi - g.origin().y()) / res - 0.5f));
  const float ox = anchor.x() - g.origin().x();
  int visited = 0;
  for (int row = static_cast<int>(r_lo); static_cast<float>(row) <= r_hi; ++row) {
    const float dy = g.origin().y() + (static_cast<float>(row) + 0.5f) * res - anchor.y();
    float x_lo = -INFINITY, x_hi = INFINITY;
    for (int k = 0; k < n; ++k) {
      const Slab& h = slabs[k];
      if (std::abs(h.a) < 1e-6f) {  // parallel to the row: all of it or none
        if (!(h.lo <= h.b * dy && h.b * dy <= h.hi)) x_lo = INFINITY;
        continue;
      }
      float lo = (h.lo - h.b * dy) / h.a, hi = (h.hi - h.b * dy) / h.a;
      if (lo > hi) std::swap(lo, hi);
      x_lo = std::max(x_lo, lo), x_hi = std::min(x_hi, hi);
    }
    if (!(x_lo <= x_hi)) continue;
    const float c_lo = std::clamp(std::ceil((ox + x_lo) / res - 0.5f), 0.f, last_col + 1.f);
    const float c_hi = std::min(last_col, std::floor((ox + x_hi) / res - 0.5f));
    if (!(c_lo <= c_hi)) continue;
    const int c0 = static_cast<int>(c_lo), c1 = static_cast<int>(c_hi);
    visited += c1 - c0 + 1;
    if constexpr (std::is_same_v<decltype(span(row, c0, c1)), bool>) {
      if (!span(row, c0, c1)) return visited;
    } else {
      span(row, c0, c1);
    }
  }
  return visited;
}

/// The cells of the spans, one call of fn each, counted in calls (a bool result false
/// stops the walk).
template <typename Fn>
auto eachCell(Fn& fn, int& calls) {
  return [&fn, &calls](int row, int c0, int c1) {
    for (int c = c0; c <= c1; ++c) {
      ++calls;
      if constexpr (std::is_same_v<decltype(fn(Index(row, c))), bool>) {
        if (!fn(Index(row, c))) return false;
      } else {
        fn(Index(row, c));
      }
    }
    return true;
  };
}

/// The slabs of a rectangle (|d.u| <= length / 2, |d.v| <= width / 2, d from its centre)
/// and its rows' y range; false if it covers nothing (a non-finite or negative field).
inline bool rectangleSlabs(const OrientedRectangle& r, Slab (&slabs)[2], float& y_lo, float& y_hi) {
  const float hl = 0.5f * r.length, hw = 0.5f * r.width;
  if (!(hl >= 0.f && hw >= 0.f) || !std::isfinite(hl + hw + r.yaw + r.centre.x() + r.centre.y()))
    return false;
  const float ux = std::cos(r.yaw), uy = std::sin(r.yaw);  // length axis u = (ux, uy)
  const float vx = -uy, vy = ux;                           // width axis v
  slabs[0] = {ux, uy, -hl, hl}, slabs[1] = {vx, vy, -hw, hw};
  const float ext_y = hl * std::abs(uy) + hw * std::abs(vy);
  y_lo = r.centre.y() - ext_y, y_hi = r.centre.y() + ext_y;
  return true;
}

/// The half-planes (slabs open below) of the convex hull of n <= 16 points, anchored at
/// anchor (its first vertex), and its rows' y range; false if the hull has no area or a
/// point is not finite.
inline bool hullSlabs(const Position* points, int n, Slab (&slabs)[32], int& m, Position& anchor,
                      float& y_lo, float& y_hi) {
  constexpr int kMaxPoints = 16;
  if (n < 3 || n > kMaxPoints) return false;
  Position p[kMaxPoints];
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(points[i].x() + points[i].y())) return false;
    p[i] = points[i];
  }
  // Andrew's monotone chain: the hull counter-clockwise, collinear points dropped.
  std::sort(p, p + n, [](const Position& a, const Position& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const auto cross = [](const Position& o, const Position& a, const Position& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  Position hull[2 * kMaxPoints];
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0.f) --k;
    hull[k++] = p[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0.f) --k;
    hull[k++] = p[i];
  }
  m = k - 1;  // the last point repeats the first
  if (m < 3) return false;
  // Inside: left of every edge e = q - p, i.e. e.y dx - e.x dy <= e.y p.x - e.x p.y (d, p
  // from the anchor).
  anchor = hull[0];
  y_lo = INFINITY, y_hi = -INFINITY;
  for (int i = 0; i < m; ++i) {
    const Position a = hull[i] - anchor, e = hull[i + 1] - hull[i];
    slabs[i] = {e.y(), -e.x(), -INFINITY, e.y() * a.x() - e.x() * a.y()};
    y_lo = std::min(y_lo, hull[i].y()), y_hi = std::max(y_hi, hull[i].y());
  }
  return true;
}

}  // namespace detail

/// Calls span(row, first_col, last_col) for each row of g holding cells whose centres lie
/// in r (its border included), with the interval of those cells, rows in increasing order;
/// cells outside g are left out. If span returns bool, false stops the walk there. A
/// rectangle with a non-finite or negative field covers nothing. Returns the cells in the
/// spans visited. (For tests that answer a whole interval at once, e.g. from prefix sums.)
template <typename Span>
int forEachRowSpanIn(const GridGeometry& g, const OrientedRectangle& r, Span&& span) {
  detail::Slab slabs[2];
  float y_lo, y_hi;
  if (!detail::rectangleSlabs(r, slabs, y_lo, y_hi)) return 0;
  return detail::forEachRowSpan(g, r.centre, slabs, 2, y_lo, y_hi, span);
}

/// The same cell by cell: fn(const Index&) for every cell whose centre lies in r, row by
/// row and, within a row, by increasing column (a bool result false stops the walk).
/// Returns the calls made.
template <typename Fn>
int forEachCellIn(const GridGeometry& g, const OrientedRectangle& r, Fn&& fn) {
  int calls = 0;
  forEachRowSpanIn(g, r, detail::eachCell(fn, calls));
  return calls;
}

/// forEachRowSpanIn for the convex hull of n <= 16 points (a foot's swept area: the hull
/// of its sole at the start and at the end of a swing). Fewer than three points not on a
/// line, more than 16, or a non-finite point cover nothing.
template <typename Span>
int forEachRowSpanInHull(const GridGeometry& g, const Position* points, int n, Span&& span) {
  detail::Slab slabs[32];
  int m = 0;
  Position anchor;
  float y_lo, y_hi;
  if (!detail::hullSlabs(points, n, slabs, m, anchor, y_lo, y_hi)) return 0;
  return detail::forEachRowSpan(g, anchor, slabs, m, y_lo, y_hi, span);
}

/// forEachCellIn for the convex hull of n <= 16 points.
template <typename Fn>
int forEachCellInHull(const GridGeometry& g, const Position* points, int n, Fn&& fn) {
  int calls = 0;
  forEachRowSpanInHull(g, points, n, detail::eachCell(fn, calls));
  return calls;
}

}  // namespace predmap
