#pragma once
// Internal to PlanarSegmentation's sources (planar_segmentation.cpp and
// planar_segmentation_join.cpp): the per-cell flags of region growing and the plane-fit sums.
#include <predmap/segmentation/planar_segmentation.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace predmap {

namespace detail {
/// The per-cell tests of region growing (PlanarSegmentation::computeFlags).
enum CellFlag : std::uint8_t {
  kEligible = 1,  // has a normal within max_slope of vertical and a finite height
  kHasNormal = 2,
  kGrowRight = 4,   // normal within grow_angle of the next column's
  kGrowDown = 8,    // ... of the next row's
  kSeedRight = 16,  // normal within seed_angle of the next column's
  kSeedDown = 32,   // ... of the next row's
  // Eligible, with a normal, and so are its four neighbours, each across a growable edge:
  // region growing takes every unlabelled neighbour of such a cell without looking further.
  kInterior = 64,
  // A raised cell of the host that splitHost is splitting (set and cleared around it).
  kRaisedCandidate = 128,
};

// The least-squares plane z = abc[0] x + abc[1] y + abc[2] of m (grid-origin frame) and
// the standard deviation of the distances to it; false if it is not determined.
template <typename M>
inline bool fitPlane(const M& m, Eigen::Vector3d& abc, double& deviation) {
  if (m.n < 3) return false;
  Eigen::Matrix3d A;
  A << m.xx, m.xy, m.x, m.xy, m.yy, m.y, m.x, m.y, m.n;
  const Eigen::Vector3d rhs(m.xz, m.yz, m.z);
  abc = A.ldlt().solve(rhs);
  if (!abc.allFinite()) return false;
  // Residual sum of squares of the least-squares fit, from the sums alone.
  const double rss = std::max(0.0, m.zz - abc.dot(rhs));
  deviation = std::sqrt(rss / m.n) / std::sqrt(1.0 + abc[0] * abc[0] + abc[1] * abc[1]);
  return true;
}

// RMS distance of the cells summed in m to the plane z = abc[0] x + abc[1] y + abc[2].
template <typename M>
inline double rmsDistance(const M& m, const Eigen::Vector3d& abc) {
  const double a = abc[0], b = abc[1], c = abc[2];
  // Sum of (z - a x - b y - c)^2, expanded into the moments.
  const double ss = m.zz - 2.0 * (a * m.xz + b * m.yz + c * m.z) + a * a * m.xx +
                    2.0 * a * b * m.xy + b * b * m.yy + 2.0 * a * c * m.x + 2.0 * b * c * m.y +
                    c * c * m.n;
  return std::sqrt(std::max(0.0, ss) / m.n) / std::sqrt(1.0 + a * a + b * b);
}

// Row kernels (planar_segmentation_rows.cpp).
/// The per-cell flags of one row (h, nx, ny, nz) against the next row's normals (dx, dy, dz).
void rowFlags(const float* h, const float* nx, const float* ny, const float* nz, const float* dx,
              const float* dy, const float* dz, std::uint8_t* f, int cols, float cos_slope,
              float cos_grow, float cos_seed);
/// Sets the kInterior bits of row f from it and the rows up and down (bits: a scratch row).
void interiorRow(const std::uint8_t* up, std::uint8_t* f, const std::uint8_t* down,
                 std::uint8_t* bits, int cols);
/// How many of a row's n cells are unlabelled and eligible (the only ones that can seed).
int eligibleUnlabelledInRow(const std::uint8_t* f, const std::uint32_t* label, int n);
/// How many of a row's n cells labelled id lie more than above over z + dz c.
int raisedInRow(const float* h, const std::uint32_t* label, std::uint32_t id, float z, float dz,
                float above, int n);

/// The integer moments of cells packed row << 16 | col, and their bounds (which the call
/// widens). Exact in any order.
struct CellSums {
  std::uint64_t c = 0, r = 0, cc = 0, rr = 0, rc = 0;
  std::uint32_t min_r = 0xffffu, max_r = 0, min_c = 0xffffu, max_c = 0;
};
void sumCells(const std::uint32_t* rc, std::uint32_t count, CellSums& s);
/// The height moments of those cells: out = {sum z, sum c z, sum r z, sum z^2}, z = h[cell[k]].
void sumHeights(const std::uint32_t* rc, const std::uint32_t* cell, const float* h,
                std::uint32_t count, double out[4]);

/// How many of a row's n cells are known (finite height) and unlabelled.
int unlabelledInRow(const float* h, const std::uint32_t* label, int n);

/// A plane n.p + d = 0 as a height over cell (r, c) of g: z[0] + z[1] r + z[2] c.
inline Eigen::Vector3f planeOverCells(const GridGeometry& g, const Eigen::Vector4f& pl) {
  const float res = g.resolution();
  return Eigen::Vector3f(
      -(pl[0] * (g.origin().x() + 0.5f * res) + pl[1] * (g.origin().y() + 0.5f * res) + pl[3]) /
          pl[2],
      -pl[1] * res / pl[2], -pl[0] * res / pl[2]);
}

}  // namespace detail

/// Sums for the least-squares plane z = a x + b y + c of a segment's cells, relative to the
/// grid origin for conditioning. The cell-coordinate moments are exact integers; only the
/// height moments are floating point.
struct PlanarSegmentation::PlaneSums : Moments {
  /// Accumulates cells (packed row << 16 | col) with heights z[k], for cell size res.
  void accumulate(const std::uint32_t* rc, const std::uint32_t* cell, const float* h,
                  std::uint32_t count, double res) {
    detail::CellSums cs;
    cs.min_r = min_r, cs.max_r = max_r, cs.min_c = min_c, cs.max_c = max_c;
    detail::sumCells(rc, count, cs);
    min_r = cs.min_r, max_r = cs.max_r, min_c = cs.min_c, max_c = cs.max_c;
    double hs[4];
    detail::sumHeights(rc, cell, h, count, hs);
    const auto sc = static_cast<std::int64_t>(cs.c), sr = static_cast<std::int64_t>(cs.r),
               scc = static_cast<std::int64_t>(cs.cc), srr = static_cast<std::int64_t>(cs.rr),
               src = static_cast<std::int64_t>(cs.rc);
    const double Sz = hs[0], Scz = hs[1], Srz = hs[2];
    // Cell centres: x = (c + 0.5) res, y = (r + 0.5) res.
    n = count;
    x = res * (sc + 0.5 * n);
    y = res * (sr + 0.5 * n);
    z = Sz;
    xx = res * res * (scc + sc + 0.25 * n);
    yy = res * res * (srr + sr + 0.25 * n);
    xy = res * res * (src + 0.5 * sr + 0.5 * sc + 0.25 * n);
    xz = res * (Scz + 0.5 * Sz);
    yz = res * (Srz + 0.5 * Sz);
    zz = hs[3];
  }
};

inline PlanarSegmentation::Moments& PlanarSegmentation::Moments::operator+=(const Moments& o) {
  n += o.n, x += o.x, y += o.y, z += o.z, xx += o.xx, xy += o.xy, yy += o.yy;
  xz += o.xz, yz += o.yz, zz += o.zz;
  min_r = std::min(min_r, o.min_r), min_c = std::min(min_c, o.min_c);
  max_r = std::max(max_r, o.max_r), max_c = std::max(max_c, o.max_c);
  return *this;
}

inline PlanarSegmentation::Moments& PlanarSegmentation::Moments::operator-=(const Moments& o) {
  n -= o.n, x -= o.x, y -= o.y, z -= o.z, xx -= o.xx, xy -= o.xy, yy -= o.yy;
  xz -= o.xz, yz -= o.yz, zz -= o.zz;
  return *this;
}

}  // namespace predmap
