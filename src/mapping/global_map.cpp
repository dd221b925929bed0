#include <predmap/common/error.h>
#include <predmap/mapping/global_map.h>

#include <octomap/AbstractOcTree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace predmap {

namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

GlobalMap::GlobalMap(double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    detail::throwInvalid("GlobalMap", "resolution", resolution, "must be finite and > 0");
  tree_ = std::make_unique<octomap::OcTree>(resolution);
}

GlobalMap::GlobalMap(const GlobalMap& other)
    : tree_(std::make_unique<octomap::OcTree>(*other.tree_)), revision_(other.revision_) {}

GlobalMap& GlobalMap::operator=(const GlobalMap& other) {
  if (this != &other) *this = GlobalMap(other);
  return *this;
}

GlobalMap GlobalMap::load(const std::string& path) {
  const std::string what = "GlobalMap::load: cannot read '" + path + "': ";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(what + "no such regular file");
  std::unique_ptr<octomap::OcTree> tree;
  if (endsWith(path, ".bt")) {
    tree = std::make_unique<octomap::OcTree>(0.1);
    std::ifstream in(path, std::ios::binary);
    if (!tree->readBinary(in)) throw Error(what + "not a binary OcTree (.bt) file");
  } else if (endsWith(path, ".ot")) {
    std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(path));
    auto* oc = dynamic_cast<octomap::OcTree*>(any.get());
    if (!oc) throw Error(what + "not an OcTree (.ot) file");
    any.release();
    tree.reset(oc);
  } else {
    throw Error(what + "the extension must be .bt or .ot");
  }
  return GlobalMap(std::move(tree));
}

void GlobalMap::save(const std::string& path) const {
  bool ok = false;
  if (endsWith(path, ".bt"))
    ok = tree_->writeBinaryConst(path);
  else if (endsWith(path, ".ot"))
    ok = tree_->write(path);
  else
    throw Error("GlobalMap::save: '" + path + "': the extension must be .bt or .ot");
  if (!ok) throw Error("GlobalMap::save: cannot write '" + path + "'");
}

void GlobalMap::insertScan(const octomap::Pointcloud& scan, const Eigen::Isometry3f& pose,
                           double max_range) {
  if (!pose.matrix().allFinite()) throw Error("GlobalMap::insertCloud: sensor pose has non-finite entries");
  const Eigen::Quaternionf q(pose.linear());
  const Eigen::Vector3f t = pose.translation();
  const octomap::pose6d frame(octomap::point3d(t.x(), t.y(), t.z()),
                              octomath::Quaternion(q.w(), q.x(), q.y(), q.z()));
  // Ray cast from the sensor origin; lazy evaluation plus one inner-occupancy update.
  tree_->insertPointCloud(scan, octomap::point3d(0, 0, 0), frame, max_range, true, true);
  tree_->updateInnerOccupancy();
  ++revision_;
}

const HeightGrid& GlobalMap::heightRaster(const GridGeometry& window, float min_z, float max_z) {
  if (std::isnan(min_z) || std::isnan(max_z) || min_z > max_z)
    throw Error("GlobalMap::heightRaster: min_z = " + std::to_string(min_z) + ", max_z = " +
                std::to_string(max_z) + " is not a valid band");
  if (raster_revision_ != revision_ || raster_.geometry() != window || raster_.size() != window.size() ||
      raster_min_z_ != min_z || raster_max_z_ != max_z) {
    computeRaster(window, min_z, max_z);
    raster_revision_ = revision_;
    raster_min_z_ = min_z;
    raster_max_z_ = max_z;
  }
  return raster_;
}

void GlobalMap::computeRaster(const GridGeometry& g, float min_z, float max_z) {
  raster_.reset(g, -std::numeric_limits<float>::infinity());
  if (tree_->size() > 0) {
    double x0, y0, z0, x1, y1, z1;
    tree_->getMetricMin(x0, y0, z0);
    tree_->getMetricMax(x1, y1, z1);
    const double lo_z = std::max<double>(z0, min_z), hi_z = std::min<double>(z1, max_z);
    const Position lo = g.origin(), hi = g.origin() + g.length();
    const double bx0 = std::max<double>(x0, lo.x()), by0 = std::max<double>(y0, lo.y());
    const double bx1 = std::min<double>(x1, hi.x()), by1 = std::min<double>(y1, hi.y());
    if (bx0 < bx1 && by0 < by1 && lo_z <= hi_z) {
      const float inv = 1.f / g.resolution();
      const octomap::point3d bmin(bx0, by0, lo_z), bmax(bx1, by1, hi_z);
      for (auto it = tree_->begin_leafs_bbx(bmin, bmax), end = tree_->end_leafs_bbx(); it != end; ++it) {
        if (!tree_->isNodeOccupied(*it)) continue;
        const float half = 0.5f * static_cast<float>(it.getSize());
        // The voxel's centre: within half a voxel of the surface that occupied it, where its
        // top would overstate every surface by up to a voxel.
        const float top = static_cast<float>(it.getZ());
        if (top < min_z || top > max_z) continue;
        // A leaf may be larger than a cell (pruned nodes): it covers a block of cells. Its
        // footprint is shrunk by a hair so that a leaf ending on a cell border does not
        // spill into the next cell through rounding.
        const float h = half * (1.f - 1e-4f);
        const int c0 = std::max(0, static_cast<int>(std::floor((it.getX() - h - lo.x()) * inv)));
        const int c1 = std::min(g.cols() - 1, static_cast<int>(std::floor((it.getX() + h - lo.x()) * inv)));
        const int r0 = std::max(0, static_cast<int>(std::floor((it.getY() - h - lo.y()) * inv)));
        const int r1 = std::min(g.rows() - 1, static_cast<int>(std::floor((it.getY() + h - lo.y()) * inv)));
        for (int r = r0; r <= r1; ++r) {
          float* row = raster_.row(r);
          for (int c = c0; c <= c1; ++c) row[c] = std::max(row[c], top);
        }
      }
    }
  }
  raster_.data() = (raster_.data() == -std::numeric_limits<float>::infinity()).select(HeightGrid::kUnknown, raster_.data());
}

}  // namespace predmap
