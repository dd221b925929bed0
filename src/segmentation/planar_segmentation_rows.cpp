// PlanarSegmentation's row kernels (declared in planar_segmentation_detail.h): the
// branch-free passes over a row or a segment's cells that the compilers vectorize, each
// compiled for the baseline, x86-64-v3 and x86-64-v4 (PREDMAP_SIMD_CLONES).
#include <predmap/common/simd.h>

#include "planar_segmentation_detail.h"

#include <algorithm>
#include <cstring>

namespace predmap {
namespace detail {

// The per-cell tests of region growing, for one row, precomputed branch-free so the
// breadth-first search only reads flags. dx, dy, dz: the next row's normals (a NaN row for
// the last).
PREDMAP_SIMD_CLONES
void rowFlags(const float* __restrict h, const float* __restrict nx, const float* __restrict ny,
              const float* __restrict nz, const float* __restrict dx, const float* __restrict dy,
              const float* __restrict dz, std::uint8_t* __restrict f, int cols, float cos_slope,
              float cos_grow, float cos_seed) {
  for (int c = 0; c < cols; ++c) {
    const bool has_normal = nz[c] == nz[c];
    const bool eligible = (nz[c] >= cos_slope) & (h[c] - h[c] == 0.f);
    const float down = nx[c] * dx[c] + ny[c] * dy[c] + nz[c] * dz[c];
    f[c] =
        static_cast<std::uint8_t>(eligible * kEligible + has_normal * kHasNormal +
                                  (down >= cos_grow) * kGrowDown + (down >= cos_seed) * kSeedDown);
  }
  for (int c = 0; c + 1 < cols; ++c) {
    const float right = nx[c] * nx[c + 1] + ny[c] * ny[c + 1] + nz[c] * nz[c + 1];
    f[c] = static_cast<std::uint8_t>(f[c] + (right >= cos_grow) * kGrowRight +
                                     (right >= cos_seed) * kSeedRight);
  }
}
// Sets the kInterior bits of a row's inner cells (up, down: the rows above and below),
// computed out of place first, so that both loops vectorize.
PREDMAP_SIMD_CLONES
void interiorRow(const std::uint8_t* __restrict up, std::uint8_t* __restrict f,
                 const std::uint8_t* __restrict down, std::uint8_t* __restrict bits, int cols) {
  constexpr std::uint8_t kSurface = kEligible | kHasNormal;
  for (int c = 1; c + 1 < cols; ++c) {
    const bool surfaces = ((f[c] & kSurface) == kSurface) & ((f[c - 1] & kSurface) == kSurface) &
                          ((f[c + 1] & kSurface) == kSurface) & ((up[c] & kSurface) == kSurface) &
                          ((down[c] & kSurface) == kSurface);
    const bool edges = ((f[c - 1] & kGrowRight) != 0) & ((f[c] & kGrowRight) != 0) &
                       ((up[c] & kGrowDown) != 0) & ((f[c] & kGrowDown) != 0);
    bits[c] = static_cast<std::uint8_t>((surfaces & edges) * kInterior);
  }
  for (int c = 1; c + 1 < cols; ++c) f[c] = static_cast<std::uint8_t>(f[c] | bits[c]);
}

// How many of a row's cells are unlabelled and eligible (the only ones that can seed).
PREDMAP_SIMD_CLONES
int eligibleUnlabelledInRow(const std::uint8_t* __restrict f, const std::uint32_t* __restrict label,
                            int n) {
  int count = 0;
  for (int c = 0; c < n; ++c) {
    // Both operands as 32-bit integers (kEligible is bit 0), which GCC vectorizes; a bool
    // from the byte it does not.
    const std::uint32_t eligible = f[c] & kEligible;
    count += static_cast<int>((label[c] == 0u) & eligible);
  }
  return count;
}
// How many of a row's cells labelled id lie more than above over z + dz c (an integer
// count, so that the loop vectorizes; a float max would not, for NaN's sake).
PREDMAP_SIMD_CLONES
int raisedInRow(const float* __restrict h, const std::uint32_t* __restrict label, std::uint32_t id,
                float z, float dz, float above, int n) {
  int count = 0;
  for (int c = 0; c < n; ++c)
    count += (label[c] == id) & (h[c] - (z + dz * static_cast<float>(c)) > above);
  return count;
}

// The integer moments in their own loop, so that it vectorizes (the products fit 32 bits:
// rows < 2^15, cols < 2^16).
PREDMAP_SIMD_CLONES
void sumCells(const std::uint32_t* __restrict rc, std::uint32_t count, CellSums& s) {
  std::uint64_t sc = 0, sr = 0, scc = 0, srr = 0, src = 0;
  std::uint32_t r0 = s.min_r, r1 = s.max_r, c0 = s.min_c, c1 = s.max_c;
  for (std::uint32_t k = 0; k < count; ++k) {
    const std::uint32_t r = (rc[k] >> 16) & 0x7fffu, c = rc[k] & 0xffffu;
    r0 = std::min(r0, r), r1 = std::max(r1, r), c0 = std::min(c0, c), c1 = std::max(c1, c);
    sc += c, sr += r, scc += c * c, srr += r * r, src += r * c;
  }
  s.c += sc, s.r += sr, s.cc += scc, s.rr += srr, s.rc += src;
  s.min_r = r0, s.max_r = r1, s.min_c = c0, s.max_c = c1;
}

// Four lanes of height sums (cells k = j mod 4 in lane j), added at the end: four
// independent chains, in GCC's and Clang's vector types (AVX in the x86-64-v3 and -v4
// clones, SSE2 pairs in the baseline), which the compilers did not find on their own for the
// conversions.
PREDMAP_SIMD_CLONES
void sumHeights(const std::uint32_t* __restrict rc, const std::uint32_t* __restrict cell,
                const float* __restrict h, std::uint32_t count, double out[4]) {
  typedef double v4d __attribute__((vector_size(32)));
  typedef float v4f __attribute__((vector_size(16)));
  typedef std::uint32_t v4u __attribute__((vector_size(16)));
  typedef std::int32_t v4i __attribute__((vector_size(16)));  // converts in one instruction
  v4d z = {0, 0, 0, 0}, cz = z, rz = z, zz = z;
  std::uint32_t k = 0;
  for (; k + 4 <= count; k += 4) {
    v4u packed;
    std::memcpy(&packed, rc + k, sizeof packed);
    const v4d r = __builtin_convertvector(reinterpret_cast<v4i>((packed >> 16) & 0x7fffu), v4d);
    const v4d c = __builtin_convertvector(reinterpret_cast<v4i>(packed & 0xffffu), v4d);
    const v4f hf = {h[cell[k]], h[cell[k + 1]], h[cell[k + 2]], h[cell[k + 3]]};
    const v4d hz = __builtin_convertvector(hf, v4d);
    z += hz, cz += c * hz, rz += r * hz, zz += hz * hz;
  }
  for (int j = 0; k < count; ++k, ++j) {
    const double hz = h[cell[k]];
    const double r = static_cast<double>((rc[k] >> 16) & 0x7fffu),
                 c = static_cast<double>(rc[k] & 0xffffu);
    z[j] += hz, cz[j] += c * hz, rz[j] += r * hz, zz[j] += hz * hz;
  }
  out[0] = (z[0] + z[1]) + (z[2] + z[3]);
  out[1] = (cz[0] + cz[1]) + (cz[2] + cz[3]);
  out[2] = (rz[0] + rz[1]) + (rz[2] + rz[3]);
  out[3] = (zz[0] + zz[1]) + (zz[2] + zz[3]);
}

// How many of a row's cells are known and unlabelled.
PREDMAP_SIMD_CLONES
int unlabelledInRow(const float* __restrict h, const std::uint32_t* __restrict label, int n) {
  int count = 0;
  for (int c = 0; c < n; ++c) count += (label[c] == 0) & (h[c] - h[c] == 0.f);
  return count;
}
}  // namespace detail
}  // namespace predmap
