#include <predmap/common/error.h>
#include <predmap/segmentation/planar_segmentation.h>

#include "planar_segmentation_detail.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace predmap {

using detail::fitPlane;
using detail::kEligible;
using detail::kGrowDown;
using detail::kGrowRight;
using detail::kHasNormal;
using detail::kInterior;
using detail::kRaisedCandidate;
using detail::kSeedDown;
using detail::kSeedRight;

namespace {
constexpr float kDegToRad = static_cast<float>(M_PI / 180.0);

void checkAngle(const char* name, float deg) {
  if (!(deg > 0.f && deg <= 90.f))
    detail::throwInvalid("PlanarSegmentation", name, deg, "must be in (0, 90] degrees");
}
}  // namespace

void PlanarSegmentation::setParameters(const Parameters& p) {
  checkAngle("seed_angle_deg", p.seed_angle_deg);
  checkAngle("grow_angle_deg", p.grow_angle_deg);
  checkAngle("max_slope_deg", p.max_slope_deg);
  if (!(p.max_deviation >= 0.f) || !std::isfinite(p.max_deviation))
    detail::throwInvalid("PlanarSegmentation", "max_deviation", p.max_deviation, "must be >= 0");
  if (p.min_planar_cells < 1)
    detail::throwInvalid("PlanarSegmentation", "min_planar_cells", p.min_planar_cells,
                         "must be >= 1");
  if (!(p.attach_tolerance >= 0.f) || !std::isfinite(p.attach_tolerance))
    detail::throwInvalid("PlanarSegmentation", "attach_tolerance", p.attach_tolerance,
                         "must be >= 0");
  if (p.min_plateau_cells < 0)
    detail::throwInvalid("PlanarSegmentation", "min_plateau_cells", p.min_plateau_cells,
                         "must be >= 0");
  if (!(p.plateau_step > 0.f) || !std::isfinite(p.plateau_step))
    detail::throwInvalid("PlanarSegmentation", "plateau_step", p.plateau_step,
                         "must be finite and > 0");
  if (!(p.plateau_reach >= 0.f) || !(p.plateau_reach <= 1.f))
    detail::throwInvalid("PlanarSegmentation", "plateau_reach", p.plateau_reach,
                         "must be in [0, 1] m");
  if (!(p.plateau_rim_share > 0.f) || !(p.plateau_rim_share <= 1.f))
    detail::throwInvalid("PlanarSegmentation", "plateau_rim_share", p.plateau_rim_share,
                         "must be in (0, 1]");
  checkAngle("plateau_max_tilt_deg", p.plateau_max_tilt_deg);
  checkAngle("step_parallel_deg", p.step_parallel_deg);
  if (!(p.coplanar_ratio >= 0.f) || !std::isfinite(p.coplanar_ratio))
    detail::throwInvalid("PlanarSegmentation", "coplanar_ratio", p.coplanar_ratio,
                         "must be finite and >= 0");
  if (!(p.on_plane_ratio >= 0.f) || !std::isfinite(p.on_plane_ratio))
    detail::throwInvalid("PlanarSegmentation", "on_plane_ratio", p.on_plane_ratio,
                         "must be finite and >= 0");
  if (!(p.coplanar_floor >= 0.f) || !std::isfinite(p.coplanar_floor))
    detail::throwInvalid("PlanarSegmentation", "coplanar_floor", p.coplanar_floor,
                         "must be finite and >= 0");
  params_ = p;
  cos_seed_ = std::cos(p.seed_angle_deg * kDegToRad);
  cos_grow_ = std::cos(p.grow_angle_deg * kDegToRad);
  cos_slope_ = std::cos(p.max_slope_deg * kDegToRad);
  cos_plateau_tilt_ = std::cos(p.plateau_max_tilt_deg * kDegToRad);
  cos_step_parallel_ = std::cos(p.step_parallel_deg * kDegToRad);
}

namespace {

// Queue entries pack (row << 16 | col); bit 31 marks a leaf attached from another leaf.
constexpr std::uint32_t kOuterLeafBit = 1u << 31;
inline int rowOf(std::uint32_t rc) { return static_cast<int>((rc >> 16) & 0x7fffu); }
inline int colOf(std::uint32_t rc) { return static_cast<int>(rc & 0xffffu); }

}  // namespace

void PlanarSegmentation::computeFlags(const HeightGrid& grid, const NormalGrid& n) {
  const int rows = grid.rows(), cols = grid.cols();
  flags_.resize(grid.size());
  // The last row has no next row: compare it with NaN normals (never similar).
  nan_row_.assign(static_cast<std::size_t>(cols), NAN);
  for (int r = 0; r < rows; ++r) {
    const bool last = r + 1 == rows;
    const float* dx = last ? nan_row_.data() : n.nx.row(r + 1);
    const float* dy = last ? nan_row_.data() : n.ny.row(r + 1);
    const float* dz = last ? nan_row_.data() : n.nz.row(r + 1);
    detail::rowFlags(grid.row(r), n.nx.row(r), n.ny.row(r), n.nz.row(r), dx, dy, dz,
                     flags_.data() + static_cast<std::size_t>(r) * cols, cols, cos_slope_,
                     cos_grow_, cos_seed_);
  }
  // The interior bits, from the finished flags of three rows (none on the grid's border).
  interior_row_.assign(static_cast<std::size_t>(cols), 0);
  for (int r = 1; r + 1 < rows; ++r) {
    std::uint8_t* f = flags_.data() + static_cast<std::size_t>(r) * cols;
    detail::interiorRow(f - cols, f, f + cols, interior_row_.data(), cols);
  }
}

bool PlanarSegmentation::isSeed(int rows, int cols, int r, int c, bool relaxed) const {
  if (r == 0 || c == 0 || r + 1 >= rows || c + 1 >= cols) return false;
  const std::uint8_t* f = flags_.data();
  const std::size_t i = static_cast<std::size_t>(r) * cols + c;
  const std::uint8_t right = relaxed ? kGrowRight : kSeedRight,
                     down = relaxed ? kGrowDown : kSeedDown;
  return (f[i] & kEligible) && (f[i] & right) && (f[i - 1] & right) && (f[i] & down) &&
         (f[i - cols] & down);
}

void PlanarSegmentation::finishSegment(const HeightGrid& grid, Segment& seg, bool planar,
                                       SegmentationResult& out) {
  // The plane-fit sums, in one tight pass over the segment's cells (kept out of the
  // breadth-first search, where they would not stay in registers).
  PlaneSums s;
  s.accumulate(rc_.data(), out.cells.data() + seg.first_cell, grid.data().data(), seg.cell_count,
               grid.geometry().resolution());
  if (moments_.size() < seg.id) moments_.resize(seg.id);
  moments_[seg.id - 1] = s;
  applyFit(grid.geometry(), seg);
  classify(grid, seg, planar, out, true);
}

void PlanarSegmentation::applyFit(const GridGeometry& g, Segment& seg) const {
  const Moments& s = moments_[seg.id - 1];
  const float res = g.resolution();
  seg.area = seg.cell_count * res * res;
  seg.centroid = Eigen::Vector3f(static_cast<float>(s.x / s.n) + g.origin().x(),
                                 static_cast<float>(s.y / s.n) + g.origin().y(),
                                 static_cast<float>(s.z / s.n));
  seg.min_cell = Index(static_cast<int>(s.min_r), static_cast<int>(s.min_c));
  seg.max_cell = Index(static_cast<int>(s.max_r), static_cast<int>(s.max_c));
  seg.min = g.cellCentre(seg.min_cell);
  seg.max = g.cellCentre(seg.max_cell);
  seg.plane.setConstant(NAN);
  seg.deviation = 0.f;
  Eigen::Vector3d abc;
  double deviation = 0.0;
  if (fitPlane(s, abc, deviation)) {
    const double norm = std::sqrt(1.0 + abc[0] * abc[0] + abc[1] * abc[1]);
    seg.deviation = static_cast<float>(deviation);
    const double c0 = abc[2] - abc[0] * g.origin().x() - abc[1] * g.origin().y();
    seg.plane =
        Eigen::Vector4f(static_cast<float>(-abc[0] / norm), static_cast<float>(-abc[1] / norm),
                        static_cast<float>(1.0 / norm), static_cast<float>(-c0 / norm));
  }
}

void PlanarSegmentation::classify(const HeightGrid& grid, Segment& seg, bool planar,
                                  const SegmentationResult& out, bool packed) {
  if (planar && !(seg.deviation <= params_.max_deviation)) planar = false;
  const int cells = static_cast<int>(seg.cell_count);
  if (planar && cells < params_.min_planar_cells) {
    planar = params_.min_plateau_cells > 0 && cells >= params_.min_plateau_cells &&
             seg.plane[2] >= cos_plateau_tilt_;
    if (planar && !packed)
      packCells(out.cells.data() + seg.first_cell, seg.cell_count, grid.cols());
    planar = planar && isRaisedPlateau(grid, seg, out, true);
  }
  seg.cls = planar ? CellClass::Planar : CellClass::NonPlanar;
}

bool PlanarSegmentation::isRaisedPlateau(const HeightGrid& grid, const Segment& seg,
                                         const SegmentationResult& out, bool unknown_falls) const {
  // rc_[0, cell_count) holds the segment's cells (packed) while it is being finished.
  const int rows = grid.rows(), cols = grid.cols();
  const float* h = grid.data().data();
  const std::uint32_t* label = out.labels.data().data();
  const int reach = std::max(
      1, static_cast<int>(std::lround(params_.plateau_reach / grid.geometry().resolution())));
  const float below = seg.centroid.z() - params_.plateau_step;
  int sides = 0, falling = 0;
  for (std::uint32_t k = 0; k < seg.cell_count; ++k) {
    const int r = rowOf(rc_[k]), c = colOf(rc_[k]);
    for (const auto& [dr, dc] : {std::pair{0, 1}, {0, -1}, {1, 0}, {-1, 0}}) {
      const int r1 = r + dr, c1 = c + dc;
      if (r1 < 0 || c1 < 0 || r1 >= rows || c1 >= cols || label[r1 * cols + c1] == seg.id) continue;
      // An outer side. The grid border counts as one that does not fall; an unknown cell
      // (a shadow behind the object) as one that falls, or (unknown_falls false) not at all.
      int side = 1, falls = 0;
      for (int d = 1; d <= reach; ++d) {
        const int rr = r + d * dr, cc = c + d * dc;
        if (rr < 0 || cc < 0 || rr >= rows || cc >= cols) break;
        const float hd = h[rr * cols + cc];
        if (hd - hd != 0.f) {  // unknown (NaN or infinite)
          side = unknown_falls ? 1 : 0, falls = side;
          break;
        }
        if (hd < below) {
          falls = 1;
          break;
        }
      }
      sides += side, falling += falls;
    }
  }
  return sides > 0 && falling >= params_.plateau_rim_share * sides;
}

void PlanarSegmentation::splitRaisedPlateaus(const HeightGrid& grid, SegmentationResult& out) {
  // A low step (5 cm on a 2 cm grid) tilts the 3x3 normals on both sides of its edge by
  // 30-40 degrees, outwards on both, so one edge cell whose tilt noise brings under
  // max_slope joins the step's top to the floor. Such a top stands out of its segment's
  // plane: connected cells more than plateau_step / 2 above it whose rim falls away
  // (isRaisedPlateau) become a segment of their own. A slope or a gentle hump has a rim
  // at its own height on some side and stays.
  if (params_.min_plateau_cells == 0) return;
  const GridGeometry& g = grid.geometry();
  const int cols = g.cols();
  const float* h = grid.data().data();
  const std::uint32_t* label = out.labels.data().data();
  const float above = 0.5f * params_.plateau_step;
  const std::size_t grown = out.segments.size();
  for (std::size_t k = 0; k < grown; ++k) {
    const Segment& host = out.segments[k];
    if (host.cls != CellClass::Planar || host.cell_count < 2u * params_.min_planar_cells ||
        !host.plane.allFinite())
      continue;
    // The host plane's height over cell (r, c): z0 + zr r + zc c.
    const Eigen::Vector3f plane = detail::planeOverCells(g, host.plane);
    const float z0 = plane[0], zr = plane[1], zc = plane[2];
    raised_.clear();
    const int c0 = host.min_cell.col, c1 = host.max_cell.col;
    for (int r = host.min_cell.row; r <= host.max_cell.row; ++r) {
      const std::size_t row = static_cast<std::size_t>(r) * cols;
      const float zrow = z0 + zr * r;
      // A vectorized pass first (most rows hold no raised cell), then the cells.
      if (detail::raisedInRow(h + row + c0, label + row + c0, host.id, zrow + zc * c0, zc, above,
                              c1 - c0 + 1) == 0)
        continue;
      for (int c = c0; c <= c1; ++c)
        if (label[row + c] == host.id && h[row + c] - (zrow + zc * c) > above)
          raised_.push_back(static_cast<std::uint32_t>(row + c));
    }
    if (raised_.size() < static_cast<std::size_t>(params_.min_plateau_cells)) continue;
    for (const std::uint32_t i : raised_) flags_[i] |= kRaisedCandidate;
    splitHost(grid, k, plane, out);
    for (const std::uint32_t i : raised_) flags_[i] &= static_cast<std::uint8_t>(~kRaisedCandidate);
  }
}

void PlanarSegmentation::splitHost(const HeightGrid& grid, std::size_t host_index,
                                   const Eigen::Vector3f& plane, SegmentationResult& out) {
  constexpr std::uint32_t kRejected = 0xfffffff0u;  // a raised component that stays in the host
  const int rows = grid.rows(), cols = grid.cols();
  const float* h = grid.data().data();
  std::uint32_t* label = out.labels.data().data();
  const std::uint32_t host_id = out.segments[host_index].id;
  // raised_ holds exactly the candidate cells, marked kRaisedCandidate in flags_.
  const std::uint8_t* f = flags_.data();
  const auto raised = [&](std::uint32_t i) {
    return label[i] == host_id && (f[i] & kRaisedCandidate) != 0;
  };
  const std::size_t first_new = out.segments.size();
  parts_.clear();  // the accepted components' cells, segment after segment
  for (const std::uint32_t start : raised_) {
    if (label[start] != host_id) continue;  // in a component already
    const std::size_t begin = parts_.size();
    const auto id = static_cast<std::uint32_t>(out.segments.size() + 1);
    parts_.push_back(start);
    label[start] = id;
    for (std::size_t q = begin; q < parts_.size(); ++q) {
      const std::uint32_t i = parts_[q];
      const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
      const auto visit = [&](std::uint32_t j) {
        if (raised(j)) label[j] = id, parts_.push_back(j);
      };
      if (c > 0) visit(i - 1);
      if (c + 1 < cols) visit(i + 1);
      if (r > 0) visit(i - cols);
      if (r + 1 < rows) visit(i + cols);
    }
    Segment part;
    part.id = id;
    part.cell_count = static_cast<std::uint32_t>(parts_.size() - begin);
    bool keep = part.cell_count >= static_cast<std::uint32_t>(params_.min_plateau_cells);
    if (keep) {
      packCells(parts_.data() + begin, part.cell_count, cols);
      double sum = 0.0, rise = 0.0;  // mean height; mean height above the host's plane
      for (std::size_t q = begin; q < parts_.size(); ++q) {
        const std::uint32_t i = parts_[q];
        sum += h[i];
        rise += h[i] - (plane[0] + plane[1] * static_cast<float>(i / cols) +
                        plane[2] * static_cast<float>(i % cols));
      }
      part.centroid.z() = static_cast<float>(sum / part.cell_count);
      // A step stands a whole plateau_step out of the plane, not only its noisiest cells.
      // Unknown cells do not count in the rim here: next to a camera's shadows and beyond
      // its range, a patch of far floor that noise lifts would otherwise qualify.
      keep =
          rise >= params_.plateau_step * part.cell_count && isRaisedPlateau(grid, part, out, false);
    }
    if (!keep) {
      for (std::size_t q = begin; q < parts_.size(); ++q) label[parts_[q]] = kRejected;
      parts_.resize(begin);
      continue;
    }
    part.first_cell = static_cast<std::uint32_t>(begin);  // relative for now
    out.segments.push_back(part);
  }
  // Give the rejected cells back, then lay out the host's range: its own cells first,
  // the new segments' after them.
  Segment& host = out.segments[host_index];
  std::uint32_t* cells = out.cells.data() + host.first_cell;
  std::uint32_t kept = 0;
  for (std::uint32_t j = 0; j < host.cell_count; ++j) {
    const std::uint32_t i = cells[j];
    if (label[i] == kRejected) label[i] = host_id;
    if (label[i] == host_id) cells[kept++] = i;
  }
  if (out.segments.size() == first_new) return;
  std::copy(parts_.begin(), parts_.end(), cells + kept);
  for (std::size_t k = first_new; k < out.segments.size(); ++k) {
    Segment& part = out.segments[k];
    part.first_cell += host.first_cell + kept;
    packCells(out.cells.data() + part.first_cell, part.cell_count, cols);
    finishSegment(grid, part, true, out);
  }
  Segment& shrunk = out.segments[host_index];
  shrunk.cell_count = kept;
  packCells(out.cells.data() + shrunk.first_cell, kept, cols);
  finishSegment(grid, shrunk, true, out);
}

void PlanarSegmentation::levelSeedlessTops(const HeightGrid& grid, SegmentationResult& out,
                                           std::size_t first) {
  // A small post's top under noise may hold no seed at all (its 3x3 normals, each window
  // near the rim, scatter by 30-60 degrees), so step 7 grows it with its stray rim cells
  // into one non-planar segment. Judged by heights instead: its cells within plateau_step
  // of its median height, if they are most of it, fit a plane within max_deviation, stand
  // level, rise as a plateau over their surroundings and do not bulge like a ball's cap,
  // are a planar segment; the rest stays non-planar.
  if (params_.min_plateau_cells == 0) return;
  const GridGeometry& g = grid.geometry();
  const int cols = g.cols();
  const float* h = grid.data().data();
  std::uint32_t* label = out.labels.data().data();
  const std::size_t grown = out.segments.size();
  const auto min_cells = static_cast<std::uint32_t>(params_.min_plateau_cells);
  const auto max_cells = 4u * static_cast<std::uint32_t>(params_.min_planar_cells);
  for (std::size_t k = first; k < grown; ++k) {
    const Segment& s = out.segments[k];
    const std::uint32_t n = s.cell_count;
    if (n < min_cells || n > max_cells) continue;
    std::uint32_t* cells = out.cells.data() + s.first_cell;
    heights_.resize(n);
    for (std::uint32_t j = 0; j < n; ++j) heights_[j] = h[cells[j]];
    std::nth_element(heights_.begin(), heights_.begin() + n / 2, heights_.end());
    const float lowest = heights_[n / 2] - params_.plateau_step;
    std::uint32_t* const rest =
        std::partition(cells, cells + n, [&](std::uint32_t i) { return h[i] >= lowest; });
    const auto top = static_cast<std::uint32_t>(rest - cells);
    if (top < min_cells || 4 * top < 3 * n) continue;  // (the order of a segment's cells is free)
    const auto rest_id = static_cast<std::uint32_t>(out.segments.size() + 1);
    for (const std::uint32_t* c = rest; c != cells + n; ++c) label[*c] = rest_id;
    Segment level = s;
    level.cell_count = top;
    const Moments saved = moments_[s.id - 1];
    packCells(cells, top, cols);
    PlaneSums sums;
    sums.accumulate(rc_.data(), cells, h, top, g.resolution());
    moments_[s.id - 1] = sums;
    applyFit(g, level);
    if (!(level.deviation <= params_.max_deviation) || !(level.plane[2] >= cos_plateau_tilt_) ||
        bulges(g, level, h) || !isRaisedPlateau(grid, level, out, true)) {
      for (const std::uint32_t* c = rest; c != cells + n; ++c) label[*c] = s.id;
      moments_[s.id - 1] = saved;
      continue;
    }
    level.cls = CellClass::Planar;
    Segment remainder;
    remainder.id = rest_id;
    remainder.first_cell = s.first_cell + top;
    remainder.cell_count = n - top;
    out.segments[k] = level;
    if (remainder.cell_count == 0) continue;
    packCells(out.cells.data() + remainder.first_cell, remainder.cell_count, cols);
    finishSegment(grid, remainder, false, out);
    out.segments.push_back(remainder);
  }
}

bool PlanarSegmentation::bulges(const GridGeometry& g, const Segment& s, const float* h) const {
  // The cells' distances to the segment's plane against their squared distance q from its
  // centre (rc_ holds its packed cells): a ball's cap falls away from its middle, d < 0;
  // a flat top's rim, rounded by the median, by well under plateau_step.
  const std::uint32_t n = s.cell_count;
  double mr = 0.0, mc = 0.0;
  for (std::uint32_t k = 0; k < n; ++k) mr += rowOf(rc_[k]), mc += colOf(rc_[k]);
  mr /= n, mc /= n;
  const Eigen::Vector3f z = detail::planeOverCells(g, s.plane);
  double sq = 0.0, sqq = 0.0, se = 0.0, seq = 0.0, qmax = 0.0;
  for (std::uint32_t k = 0; k < n; ++k) {
    const int r = rowOf(rc_[k]), c = colOf(rc_[k]);
    const double q = (r - mr) * (r - mr) + (c - mc) * (c - mc);
    const double e = h[static_cast<std::size_t>(r) * g.cols() + c] - (z[0] + z[1] * r + z[2] * c);
    sq += q, sqq += q * q, se += e, seq += e * q, qmax = std::max(qmax, q);
  }
  const double var = sqq - sq * sq / n;
  if (!(var > 0.0)) return false;
  const double d = (seq - se * sq / n) / var;  // metres per cell squared
  return -d * qmax > params_.plateau_step;
}

void PlanarSegmentation::packCells(const std::uint32_t* cells, std::uint32_t count, int cols) {
  for (std::uint32_t k = 0; k < count; ++k) rc_[k] = (cells[k] / cols) << 16 | (cells[k] % cols);
}

void PlanarSegmentation::growPlanar(const HeightGrid& grid, int seed, SegmentationResult& out) {
  const int rows = grid.rows(), cols = grid.cols();
  const float* h = grid.data().data();
  const std::uint8_t* f = flags_.data();
  const float tolerance = params_.attach_tolerance;
  std::uint32_t* label = out.labels.data().data();
  std::uint32_t* cells = out.cells.data();
  Segment seg;
  seg.id = static_cast<std::uint32_t>(out.segments.size() + 1);
  seg.first_cell = static_cast<std::uint32_t>(cursor_);
  // The segment's cells are counted from 0 in both arrays: seg_cells (its part of out.cells,
  // which doubles as the breadth-first queue) and queued (each cell's packed (row, col), so
  // no cell index is ever divided). n, a local, stays in a register.
  std::uint32_t* seg_cells = cells + seg.first_cell;
  std::uint32_t* queued = rc_.data();
  std::size_t n = 0;
  auto take = [&](std::uint32_t i, int r, int c, std::uint32_t mark) {
    label[i] = seg.id;
    // Plain stores into storage sized for the whole grid: no capacity checks per cell.
    seg_cells[n] = i;
    queued[n] = static_cast<std::uint32_t>(r) << 16 | static_cast<std::uint32_t>(c) | mark;
    ++n;
  };
  take(static_cast<std::uint32_t>(seed), seed / cols, seed % cols, 0u);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = seg_cells[k];
    // A cell without a normal is attached by height as a leaf. A leaf attached from a
    // surface cell may attach one more leaf (the grid's corners touch only border leaves),
    // which attaches nothing: chains of leaves along a shadow's rim cannot climb an
    // object's side in small steps.
    const std::uint8_t fi = f[i];
    const std::uint32_t rc = queued[k];
    if (fi & kInterior) {  // the tests below would all pass for every unlabelled neighbour
      const int r = rowOf(rc), c = colOf(rc);
      if (label[i - 1] == 0) take(i - 1, r, c - 1, 0u);
      if (label[i + 1] == 0) take(i + 1, r, c + 1, 0u);
      if (label[i - cols] == 0) take(i - cols, r - 1, c, 0u);
      if (label[i + cols] == 0) take(i + cols, r + 1, c, 0u);
      continue;
    }
    const bool leaf = !(fi & kHasNormal);
    const bool outer_leaf = rc & kOuterLeafBit;
    const int r = rowOf(rc), c = colOf(rc);
    const std::uint32_t mark = leaf ? kOuterLeafBit : 0u;
    // One neighbour j; similar: whether the normals across the shared edge allow growth.
    auto visit = [&](std::uint32_t j, int rj, int cj, bool similar) {
      if (label[j] != 0) return;
      if (f[j] & kHasNormal) {
        if (leaf || !(f[j] & kEligible) || !similar) return;
      } else if (outer_leaf || !(std::abs(h[j] - h[i]) <= tolerance)) {
        return;  // (false for NaN/Inf heights)
      }
      take(j, rj, cj, mark);
    };
    if (c > 0) visit(i - 1, r, c - 1, f[i - 1] & kGrowRight);
    if (c + 1 < cols) visit(i + 1, r, c + 1, fi & kGrowRight);
    if (r > 0) visit(i - cols, r - 1, c, f[i - cols] & kGrowDown);
    if (r + 1 < rows) visit(i + cols, r + 1, c, fi & kGrowDown);
  }
  cursor_ += n;
  seg.cell_count = static_cast<std::uint32_t>(n);
  finishSegment(grid, seg, true, out);
  out.segments.push_back(seg);
}

void PlanarSegmentation::growNonPlanar(const HeightGrid& grid, int seed, SegmentationResult& out) {
  const int rows = grid.rows(), cols = grid.cols();
  const float* h = grid.data().data();
  std::uint32_t* label = out.labels.data().data();
  std::uint32_t* cells = out.cells.data();
  std::uint32_t* queued = rc_.data();
  Segment seg;
  seg.id = static_cast<std::uint32_t>(out.segments.size() + 1);
  seg.first_cell = static_cast<std::uint32_t>(cursor_);
  // rc_ holds each taken cell's packed (row, col), so no cell index is ever divided.
  auto take = [&](std::uint32_t i, int r, int c, std::uint32_t mark = 0u) {
    label[i] = seg.id;
    // Plain stores into storage sized for the whole grid: no capacity checks per cell.
    cells[cursor_] = i;
    queued[cursor_ - seg.first_cell] =
        static_cast<std::uint32_t>(r) << 16 | static_cast<std::uint32_t>(c) | mark;
    ++cursor_;
  };
  take(static_cast<std::uint32_t>(seed), seed / cols, seed % cols);
  for (std::size_t k = seg.first_cell; k < cursor_; ++k) {
    const std::uint32_t i = cells[k];
    const std::uint32_t rc = queued[k - seg.first_cell];
    const int r = rowOf(rc), c = colOf(rc);
    if (c > 0 && label[i - 1] == 0 && std::isfinite(h[i - 1])) take(i - 1, r, c - 1);
    if (c + 1 < cols && label[i + 1] == 0 && std::isfinite(h[i + 1])) take(i + 1, r, c + 1);
    if (r > 0 && label[i - cols] == 0 && std::isfinite(h[i - cols])) take(i - cols, r - 1, c);
    if (r + 1 < rows && label[i + cols] == 0 && std::isfinite(h[i + cols]))
      take(i + cols, r + 1, c);
  }
  seg.cell_count = static_cast<std::uint32_t>(cursor_ - seg.first_cell);
  finishSegment(grid, seg, false, out);
  out.segments.push_back(seg);
}

void PlanarSegmentation::growFromSeeds(const HeightGrid& grid, SegmentationResult& out) {
  const GridGeometry& g = grid.geometry();
  const std::uint32_t* label = out.labels.data().data();
  for (int r = 0; r < g.rows(); ++r) {
    // Most rows hold no unlabelled eligible cell once the floor has grown: a vectorized
    // count first. Labels are only ever set here, so a row found empty stays empty.
    const std::size_t row = static_cast<std::size_t>(r) * g.cols();
    if (detail::eligibleUnlabelledInRow(flags_.data() + row, label + row, g.cols()) == 0) continue;
    for (int c = 0; c < g.cols(); ++c) {
      const std::size_t i = row + c;
      if (label[i] != 0) continue;
      if (isSeed(g.rows(), g.cols(), r, c, false))
        growPlanar(grid, static_cast<int>(i), out);
      else if (isSeed(g.rows(), g.cols(), r, c, true))
        relaxed_seeds_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  // Then seeds only as strict as growing (grow_angle), where no region has grown: a small
  // object's top under noise may hold no strict seed at all. What is left by then is tops,
  // rims and edges; what grows from them must still pass the deviation and size or
  // plateau tests.
  for (const std::uint32_t i : relaxed_seeds_)
    if (label[i] == 0) growPlanar(grid, static_cast<int>(i), out);
}

void PlanarSegmentation::growNonPlanarRest(const HeightGrid& grid, SegmentationResult& out) {
  const GridGeometry& g = grid.geometry();
  const float* h = grid.data().data();
  const std::uint32_t* label = out.labels.data().data();
  for (int r = 0; r < g.rows(); ++r) {
    const std::size_t row = static_cast<std::size_t>(r) * g.cols();
    if (detail::unlabelledInRow(h + row, label + row, g.cols()) == 0) continue;
    for (std::size_t i = row; i < row + g.cols(); ++i)
      if (label[i] == 0 && std::isfinite(h[i])) growNonPlanar(grid, static_cast<int>(i), out);
  }
}

void PlanarSegmentation::segment(const HeightGrid& grid, const NormalGrid& normals,
                                 SegmentationResult& out) {
  const GridGeometry& g = grid.geometry();
  if (normals.geometry() != g || normals.nx.size() != g.size())
    throw Error("PlanarSegmentation::segment: the normals' grid (" +
                std::to_string(normals.nx.rows()) + " x " + std::to_string(normals.nx.cols()) +
                ") is not the height grid's (" + std::to_string(g.rows()) + " x " +
                std::to_string(g.cols()) + ")");
  // Cells are queued as packed (row, col) pairs of 15 and 16 bits.
  if (g.rows() > 32767 || g.cols() > 65535)
    throw Error("PlanarSegmentation::segment: grid of " + std::to_string(g.rows()) + " x " +
                std::to_string(g.cols()) + " cells; rows must be <= 32767 and cols <= 65535");
  if (out.labels.geometry() != g || out.labels.size() != g.size()) {
    out.labels.reset(g, 0u);
    out.classes.reset(g, CellClass::Unknown);
  } else {
    out.labels.data().setZero();
  }
  out.segments.clear();
  out.cells.resize(g.size());
  rc_.resize(g.size());
  cursor_ = 0;
  relaxed_seeds_.clear();
  // Infinite heights are not measurements: treat them as unknown, like NaN.
  computeFlags(grid, normals);
  growFromSeeds(grid, out);
  mergeCoplanarRegions(grid, out);
  splitRaisedPlateaus(grid, out);
  absorbOnPlaneCells(grid, out);
  const std::size_t first_non_planar = out.segments.size();
  growNonPlanarRest(grid, out);
  levelSeedlessTops(grid, out, first_non_planar);
  out.cells.resize(cursor_);  // shrinks only: the storage stays for the next call
  // The class layer in one sequential pass, from each cell's segment.
  class_of_.resize(out.segments.size() + 1);
  class_of_[0] = CellClass::Unknown;
  for (const Segment& s : out.segments) class_of_[s.id] = s.cls;
  const std::uint32_t* label = out.labels.data().data();
  CellClass* cls = out.classes.data().data();
  for (std::size_t i = 0; i < g.size(); ++i) cls[i] = class_of_[label[i]];
}

}  // namespace predmap
