#include <predmap/common/error.h>
#include <predmap/segmentation/planar_segmentation.h>

#include <Eigen/Cholesky>

#include <cmath>

namespace predmap {

namespace {
constexpr float kDegToRad = static_cast<float>(M_PI / 180.0);

void checkAngle(const char* name, float deg) {
  if (!(deg > 0.f && deg <= 90.f))
    detail::throwInvalid("PlanarSegmentation", name, deg, "must be in (0, 90] degrees");
}
}  // namespace

/// Sums for the least-squares plane z = a x + b y + c of a segment's cells, in double and
/// relative to the grid origin for conditioning.
struct PlanarSegmentation::PlaneSums {
  double n = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, yy = 0, xz = 0, yz = 0, zz = 0;
  void add(double px, double py, double pz) {
    n += 1, x += px, y += py, z += pz;
    xx += px * px, xy += px * py, yy += py * py;
    xz += px * pz, yz += py * pz, zz += pz * pz;
  }
};

void PlanarSegmentation::setParameters(const Parameters& p) {
  checkAngle("seed_angle_deg", p.seed_angle_deg);
  checkAngle("grow_angle_deg", p.grow_angle_deg);
  checkAngle("max_slope_deg", p.max_slope_deg);
  if (!(p.max_deviation >= 0.f) || !std::isfinite(p.max_deviation))
    detail::throwInvalid("PlanarSegmentation", "max_deviation", p.max_deviation, "must be >= 0");
  if (p.min_planar_cells < 1)
    detail::throwInvalid("PlanarSegmentation", "min_planar_cells", p.min_planar_cells, "must be >= 1");
  if (!(p.attach_tolerance >= 0.f) || !std::isfinite(p.attach_tolerance))
    detail::throwInvalid("PlanarSegmentation", "attach_tolerance", p.attach_tolerance, "must be >= 0");
  params_ = p;
  cos_seed_ = std::cos(p.seed_angle_deg * kDegToRad);
  cos_grow_ = std::cos(p.grow_angle_deg * kDegToRad);
  cos_slope_ = std::cos(p.max_slope_deg * kDegToRad);
}

bool PlanarSegmentation::isSeed(const NormalGrid& n, int r, int c) const {
  const int cols = n.nx.cols();
  const std::size_t i = static_cast<std::size_t>(r) * cols + c;
  const float* nx = n.nx.data().data();
  const float* ny = n.ny.data().data();
  const float* nz = n.nz.data().data();
  if (!(nz[i] >= cos_slope_)) return false;  // also false for NaN
  if (r == 0 || c == 0 || r + 1 >= n.nx.rows() || c + 1 >= cols) return false;
  for (const std::size_t j : {i - 1, i + 1, i - cols, i + cols})
    if (!(nx[i] * nx[j] + ny[i] * ny[j] + nz[i] * nz[j] >= cos_seed_)) return false;
  return true;
}

void PlanarSegmentation::finishSegment(const HeightGrid& grid, const PlaneSums& s,
                                       Segment& seg, bool planar,
                                       SegmentationResult& out) const {
  const GridGeometry& g = grid.geometry();
  const float res = g.resolution();
  seg.cell_count = static_cast<std::uint32_t>(out.cells.size() - seg.first_cell);
  seg.area = seg.cell_count * res * res;
  seg.centroid = Eigen::Vector3f(static_cast<float>(s.x / s.n) + g.origin().x(),
                                 static_cast<float>(s.y / s.n) + g.origin().y(),
                                 static_cast<float>(s.z / s.n));
  seg.min_cell = Index(g.rows(), g.cols());
  seg.max_cell = Index(-1, -1);
  for (auto it = out.cellsBegin(seg); it != out.cellsEnd(seg); ++it) {
    const Index i(static_cast<int>(*it / g.cols()), static_cast<int>(*it % g.cols()));
    seg.min_cell = seg.min_cell.min(i);
    seg.max_cell = seg.max_cell.max(i);
  }
  seg.min = g.cellCentre(seg.min_cell);
  seg.max = g.cellCentre(seg.max_cell);
  seg.plane.setConstant(NAN);
  seg.deviation = 0.f;
  if (s.n >= 3) {
    Eigen::Matrix3d A;
    A << s.xx, s.xy, s.x, s.xy, s.yy, s.y, s.x, s.y, s.n;
    const Eigen::Vector3d rhs(s.xz, s.yz, s.z);
    const Eigen::Vector3d abc = A.ldlt().solve(rhs);
    if (abc.allFinite()) {
      // Residual sum of squares of the least-squares fit, from the sums alone.
      const double rss = std::max(0.0, s.zz - abc.dot(rhs));
      const double norm = std::sqrt(1.0 + abc[0] * abc[0] + abc[1] * abc[1]);
      seg.deviation = static_cast<float>(std::sqrt(rss / s.n) / norm);
      const double c0 = abc[2] - abc[0] * g.origin().x() - abc[1] * g.origin().y();
      seg.plane = Eigen::Vector4f(static_cast<float>(-abc[0] / norm), static_cast<float>(-abc[1] / norm),
                                  static_cast<float>(1.0 / norm), static_cast<float>(-c0 / norm));
    }
  }
  if (planar && (static_cast<int>(seg.cell_count) < params_.min_planar_cells ||
                 !(seg.deviation <= params_.max_deviation)))
    planar = false;
  seg.cls = planar ? CellClass::Planar : CellClass::NonPlanar;
  CellClass* cls = out.classes.data().data();
  for (auto it = out.cellsBegin(seg); it != out.cellsEnd(seg); ++it) cls[*it] = seg.cls;
}

void PlanarSegmentation::growPlanar(const HeightGrid& grid, const NormalGrid& normals,
                                    int seed, SegmentationResult& out) {
  const int rows = grid.rows(), cols = grid.cols();
  const float res = grid.geometry().resolution();
  const float* h = grid.data().data();
  const float* nx = normals.nx.data().data();
  const float* ny = normals.ny.data().data();
  const float* nz = normals.nz.data().data();
  std::uint32_t* label = out.labels.data().data();
  Segment seg;
  seg.id = static_cast<std::uint32_t>(out.segments.size() + 1);
  seg.first_cell = static_cast<std::uint32_t>(out.cells.size());
  PlaneSums sums;
  auto take = [&](std::uint32_t i) {
    label[i] = seg.id;
    out.cells.push_back(i);
    sums.add((i % cols + 0.5) * res, (i / cols + 0.5) * res, h[i]);
  };
  take(static_cast<std::uint32_t>(seed));
  // out.cells doubles as the breadth-first queue of this segment.
  for (std::size_t k = seg.first_cell; k < out.cells.size(); ++k) {
    const std::uint32_t i = out.cells[k];
    // A cell without a normal was attached by height; from it, growth continues only to
    // other such cells (along the grid border or a shadow's rim), never onto a surface.
    const bool leaf = !(nz[i] == nz[i]);
    const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
    const std::uint32_t nb[4] = {i - 1, i + 1, i - cols, i + cols};
    const bool inside[4] = {c > 0, c + 1 < cols, r > 0, r + 1 < rows};
    for (int k4 = 0; k4 < 4; ++k4) {
      if (!inside[k4]) continue;
      const std::uint32_t j = nb[k4];
      if (label[j] != 0 || !std::isfinite(h[j])) continue;
      if (nz[j] == nz[j]) {
        if (leaf || nz[j] < cos_slope_ || nx[i] * nx[j] + ny[i] * ny[j] + nz[i] * nz[j] < cos_grow_) continue;
      } else if (!(std::abs(h[j] - h[i]) <= params_.attach_tolerance)) {
        continue;
      }
      take(j);
    }
  }
  finishSegment(grid, sums, seg, true, out);
  out.segments.push_back(seg);
}

void PlanarSegmentation::growNonPlanar(const HeightGrid& grid, int seed, SegmentationResult& out) {
  const int rows = grid.rows(), cols = grid.cols();
  const float res = grid.geometry().resolution();
  const float* h = grid.data().data();
  std::uint32_t* label = out.labels.data().data();
  Segment seg;
  seg.id = static_cast<std::uint32_t>(out.segments.size() + 1);
  seg.first_cell = static_cast<std::uint32_t>(out.cells.size());
  PlaneSums sums;
  auto take = [&](std::uint32_t i) {
    label[i] = seg.id;
    out.cells.push_back(i);
    sums.add((i % cols + 0.5) * res, (i / cols + 0.5) * res, h[i]);
  };
  take(static_cast<std::uint32_t>(seed));
  for (std::size_t k = seg.first_cell; k < out.cells.size(); ++k) {
    const std::uint32_t i = out.cells[k];
    const int r = static_cast<int>(i / cols), c = static_cast<int>(i % cols);
    if (c > 0 && label[i - 1] == 0 && std::isfinite(h[i - 1])) take(i - 1);
    if (c + 1 < cols && label[i + 1] == 0 && std::isfinite(h[i + 1])) take(i + 1);
    if (r > 0 && label[i - cols] == 0 && std::isfinite(h[i - cols])) take(i - cols);
    if (r + 1 < rows && label[i + cols] == 0 && std::isfinite(h[i + cols])) take(i + cols);
  }
  finishSegment(grid, sums, seg, false, out);
  out.segments.push_back(seg);
}

void PlanarSegmentation::segment(const HeightGrid& grid, const NormalGrid& normals,
                                 SegmentationResult& out) {
  const GridGeometry& g = grid.geometry();
  if (normals.geometry() != g || normals.nx.size() != g.size())
    throw Error("PlanarSegmentation::segment: the normals' grid (" +
                std::to_string(normals.nx.rows()) + " x " + std::to_string(normals.nx.cols()) +
                ") is not the height grid's (" + std::to_string(g.rows()) + " x " +
                std::to_string(g.cols()) + ")");
  if (out.labels.geometry() != g || out.labels.size() != g.size()) {
    out.labels.reset(g, 0u);
    out.classes.reset(g, CellClass::Unknown);
  } else {
    out.labels.data().setZero();
    out.classes.data().setConstant(CellClass::Unknown);
  }
  out.segments.clear();
  out.cells.clear();
  out.cells.reserve(g.size());
  // Infinite heights are not measurements: treat them as unknown, like NaN.
  const float* h = grid.data().data();
  const std::uint32_t* label = out.labels.data().data();
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * g.cols() + c;
      if (label[i] == 0 && std::isfinite(h[i]) && isSeed(normals, r, c))
        growPlanar(grid, normals, static_cast<int>(i), out);
    }
  for (std::size_t i = 0; i < g.size(); ++i)
    if (label[i] == 0 && std::isfinite(h[i])) growNonPlanar(grid, static_cast<int>(i), out);
}

void PlanarSegmentation::toPcl(const SegmentationResult& result,
                               pcl::PointCloud<pcl::Label>& labels,
                               std::vector<pcl::PointIndices>& indices) {
  const GridGeometry& g = result.labels.geometry();
  labels.resize(static_cast<std::size_t>(g.cols()), static_cast<std::size_t>(g.rows()));
  const std::uint32_t* l = result.labels.data().data();
  for (std::size_t i = 0; i < g.size(); ++i) labels[i].label = l[i];
  indices.assign(result.segments.size(), pcl::PointIndices());
  for (std::size_t k = 0; k < result.segments.size(); ++k) {
    const Segment& s = result.segments[k];
    indices[k].indices.assign(result.cellsBegin(s), result.cellsEnd(s));
  }
}

}  // namespace predmap
