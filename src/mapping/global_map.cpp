// GlobalMap: construction, files, offline insertion of clouds, and the height raster.
#include "global_map_impl.h"

#include <predmap/common/error.h>
#include <predmap/mapping/impl/global_map.hpp>

#include <octomap/AbstractOcTree.h>
#include <pcl/point_types.h>
#include <pcl/impl/instantiate.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace predmap {

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void checkProbability(const char* name, double p) {
  if (!(p > 0.0 && p < 1.0))
    detail::throwInvalid("GlobalMap::setOccupancy", name, p, "must be in (0, 1)");
}

void applyOccupancy(octomap::OcTree& tree, const GlobalMap::Occupancy& o) {
  tree.setProbHit(o.prob_hit);
  tree.setProbMiss(o.prob_miss);
  tree.setClampingThresMin(o.clamp_min);
  tree.setClampingThresMax(o.clamp_max);
}

// A z key from a height, clamped to the key range (the band may be infinite).
int clampedKey(double k) { return static_cast<int>(std::clamp(k, 0.0, 65535.0)); }

}  // namespace

GlobalMap::GlobalMap(double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    detail::throwInvalid("GlobalMap", "resolution", resolution, "must be finite and > 0");
  impl_ = std::make_unique<Impl>(resolution);
  applyOccupancy(impl_->tree, Occupancy());
}

GlobalMap::GlobalMap(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

GlobalMap::GlobalMap(const GlobalMap& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}

GlobalMap& GlobalMap::operator=(const GlobalMap& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}

GlobalMap::GlobalMap(GlobalMap&&) noexcept = default;
GlobalMap& GlobalMap::operator=(GlobalMap&&) noexcept = default;
GlobalMap::~GlobalMap() = default;

GlobalMap GlobalMap::load(const std::string& path) {
  const std::string what = "GlobalMap::load: cannot read '" + path + "': ";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(what + "no such regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(what + "cannot open it");
  auto impl = std::make_unique<Impl>(0.1);
  if (endsWith(path, ".bt")) {
    if (!impl->tree.readBinary(in)) throw Error(what + "not a binary OcTree (.bt) file");
  } else if (endsWith(path, ".ot")) {
    std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(in));
    auto* oc = dynamic_cast<octomap::OcTree*>(any.get());
    if (!oc) throw Error(what + "not an OcTree (.ot) file");
    impl = std::make_unique<Impl>(oc->getResolution());
    impl->tree.swapContent(*oc);
  } else {
    throw Error(what + "the extension must be .bt or .ot");
  }
  if (!(impl->tree.getResolution() > 0.0) || !std::isfinite(impl->tree.getResolution()))
    throw Error(what + "its resolution is not a positive number");
  impl->readSurfaces(in, what);
  // The file's own sensor model is kept for nothing: online updates use ours.
  applyOccupancy(impl->tree, Occupancy());
  return GlobalMap(std::move(impl));
}

void GlobalMap::save(const std::string& path) const {
  const bool bt = endsWith(path, ".bt");
  if (!bt && !endsWith(path, ".ot"))
    throw Error("GlobalMap::save: '" + path + "': the extension must be .bt or .ot");
  impl_->tree.updateInnerOccupancy();  // online updates are lazy: inner nodes are stale
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  const bool ok = out && (bt ? impl_->tree.writeBinaryConst(out) : impl_->tree.write(out));
  if (ok) impl_->writeSurfaces(out);
  out.flush();
  if (!ok || !out) throw Error("GlobalMap::save: cannot write '" + path + "'");
}

void GlobalMap::setOccupancy(const Occupancy& o) {
  checkProbability("prob_hit", o.prob_hit);
  checkProbability("prob_miss", o.prob_miss);
  checkProbability("clamp_min", o.clamp_min);
  checkProbability("clamp_max", o.clamp_max);
  if (!(o.prob_hit > 0.5))
    detail::throwInvalid("GlobalMap::setOccupancy", "prob_hit", o.prob_hit, "must be > 0.5");
  if (!(o.prob_miss < 0.5))
    detail::throwInvalid("GlobalMap::setOccupancy", "prob_miss", o.prob_miss, "must be < 0.5");
  if (!(o.clamp_min < o.clamp_max))
    detail::throwInvalid("GlobalMap::setOccupancy", "clamp_min", o.clamp_min,
                         "must be below clamp_max");
  applyOccupancy(impl_->tree, o);
  for (auto& entry : impl_->surface) entry.second.hits = 0;  // saturation depends on the model
}

GlobalMap::Occupancy GlobalMap::occupancy() const {
  const octomap::OcTree& t = impl_->tree;
  return Occupancy{t.getProbHit(), t.getProbMiss(), t.getClampingThresMin(),
                   t.getClampingThresMax()};
}

void GlobalMap::insertPoints(const std::vector<Eigen::Vector3f>& points,
                             const Eigen::Isometry3f& pose, double max_range) {
  if (!pose.matrix().allFinite())
    throw Error("GlobalMap::insertCloud: sensor pose has non-finite entries");
  octomap::Pointcloud scan;
  scan.reserve(points.size());
  for (const Eigen::Vector3f& p : points) scan.push_back(p.x(), p.y(), p.z());
  const Eigen::Quaternionf q(pose.linear());
  const Eigen::Vector3f t = pose.translation();
  const octomap::pose6d frame(octomap::point3d(t.x(), t.y(), t.z()),
                              octomath::Quaternion(q.w(), q.x(), q.y(), q.z()));
  // Ray cast from the sensor origin; lazy evaluation plus one inner-occupancy update.
  impl_->tree.insertPointCloud(scan, octomap::point3d(0, 0, 0), frame, max_range, true, true);
  impl_->tree.updateInnerOccupancy();
  // The measured heights of the end points (those within range, as OctoMap took them).
  const double max_range2 =
      max_range > 0 ? max_range * max_range : std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3f& p : points) {
    if (static_cast<double>(p.squaredNorm()) > max_range2) continue;
    const Eigen::Vector3f w = pose * p;
    octomap::OcTreeKey key;
    if (impl_->tree.coordToKeyChecked(w.x(), w.y(), w.z(), key))
      impl_->addSurfaceSample(key, w.z());
  }
  for (auto& entry : impl_->surface)
    entry.second.hits = 0;  // OctoMap's rays may have missed any of them
  ++impl_->revision;
  impl_->raster_valid = false;
}

const HeightGrid& GlobalMap::heightRaster(const GridGeometry& window, float min_z, float max_z) {
  if (std::isnan(min_z) || std::isnan(max_z) || min_z > max_z)
    throw Error("GlobalMap::heightRaster: min_z = " + std::to_string(min_z) +
                ", max_z = " + std::to_string(max_z) + " is not a valid band");
  if (!impl_->rasterMatches(window, min_z, max_z)) impl_->computeRaster(window, min_z, max_z);
  return impl_->raster;
}

int GlobalMap::occupancyAt(const Eigen::Vector3f& p) const {
  const octomap::OcTreeNode* node = impl_->tree.search(p.x(), p.y(), p.z());
  if (!node) return -1;
  return impl_->tree.isNodeOccupied(node) ? 1 : 0;
}

const octomap::OcTree& GlobalMap::tree() const { return impl_->tree; }
double GlobalMap::resolution() const { return impl_->tree.getResolution(); }
std::size_t GlobalMap::size() const { return impl_->tree.size(); }
std::uint64_t GlobalMap::revision() const { return impl_->revision; }

// ---- Impl: measured heights and the raster ----

// The measured heights follow the OcTree in the file, after its last byte, where OctoMap's
// readers stop (octovis and octomap tools load such a file as it is):
//   "predmap-surface-heights 1 N\n" then N records of kx, ky, kz (uint16), z (float32), n (uint8).
namespace {
constexpr const char* kSurfaceTag = "predmap-surface-heights";
constexpr std::size_t kSurfaceRecord = 3 * sizeof(std::uint16_t) + sizeof(float) + 1;
}  // namespace

void GlobalMap::Impl::writeSurfaces(std::ostream& out) const {
  out << kSurfaceTag << " 1 " << surface.size() << "\n";
  // In key order, so that the same map always gives the same bytes.
  std::vector<std::pair<octomap::OcTreeKey, Surface>> sorted(surface.begin(), surface.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(&a.first.k[0], &a.first.k[0] + 3, &b.first.k[0],
                                        &b.first.k[0] + 3);
  });
  for (const auto& [key, s] : sorted) {
    char rec[kSurfaceRecord];
    const std::uint16_t k[3] = {key[0], key[1], key[2]};
    std::memcpy(rec, k, sizeof k);
    std::memcpy(rec + sizeof k, &s.z, sizeof s.z);
    rec[kSurfaceRecord - 1] = static_cast<char>(s.n);
    out.write(rec, sizeof rec);
  }
}

void GlobalMap::Impl::readSurfaces(std::istream& in, const std::string& what) {
  std::string tag;
  if (!(in >> tag)) return;        // a plain OctoMap file
  if (tag != kSurfaceTag) return;  // someone else's trailer: OctoMap ignores it too
  int version = 0;
  long long n = -1;
  in >> version >> n;
  if (!in || version != 1 || n < 0)
    throw Error(what + "the measured-height block's header is corrupt");
  in.get();  // the newline
  const std::streamoff here = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff left = in.tellg() - here;
  in.seekg(here);
  if (static_cast<unsigned long long>(n) * kSurfaceRecord > static_cast<unsigned long long>(left))
    throw Error(what + "the measured-height block is truncated (" + std::to_string(n) +
                " records declared)");
  const double res = tree.getResolution();
  for (long long i = 0; i < n; ++i) {
    char rec[kSurfaceRecord];
    in.read(rec, sizeof rec);
    std::uint16_t k[3];
    float z;
    std::memcpy(k, rec, sizeof k);
    std::memcpy(&z, rec + sizeof k, sizeof z);
    const int count = static_cast<unsigned char>(rec[kSurfaceRecord - 1]);
    const octomap::OcTreeKey key(k[0], k[1], k[2]);
    // A measured height lies in its voxel; anything else is a corrupt record.
    if (!std::isfinite(z) || std::abs(z - tree.keyToCoord(key[2])) > 0.5 * res + 1e-4 ||
        count < 1 || count > kMaxSurfaceSamples)
      throw Error(what + "measured-height record " + std::to_string(i) + " is corrupt");
    surface[key] = Surface{z, count};
  }
}

GlobalMap::Impl::Surface& GlobalMap::Impl::addSurfaceSample(const octomap::OcTreeKey& key,
                                                            float z) {
  Surface& s = surface[key];
  s.n = std::min(s.n + 1, kMaxSurfaceSamples);
  s.z += (z - s.z) / static_cast<float>(s.n);
  return s;
}

int GlobalMap::Impl::saturatingHits() const {
  const double range =
      octomap::logodds(tree.getClampingThresMax()) - octomap::logodds(tree.getClampingThresMin());
  return static_cast<int>(std::ceil(range / octomap::logodds(tree.getProbHit())));
}

float GlobalMap::Impl::surfaceHeight(const octomap::OcTreeKey& key) const {
  const auto it = surface.find(key);
  return it != surface.end() ? it->second.z : static_cast<float>(tree.keyToCoord(key[2]));
}

bool GlobalMap::Impl::rasterMatches(const GridGeometry& window, float min_z, float max_z) const {
  return raster_valid && raster.geometry() == window && raster.size() == window.size() &&
         raster_min_z == min_z && raster_max_z == max_z;
}

int GlobalMap::Impl::bandTopKey() const {
  return clampedKey(std::floor(raster_max_z / tree.getResolution() - 0.5) + 32768.0);
}

int GlobalMap::Impl::bandBottomKey() const {
  return clampedKey(std::ceil(raster_min_z / tree.getResolution() - 0.5) + 32768.0);
}

void GlobalMap::Impl::computeRaster(const GridGeometry& g, float min_z, float max_z) {
  raster.reset(g, HeightGrid::kUnknown);
  top_key.assign(g.size(), -1);
  keys.build(g, tree);
  raster_min_z = min_z;
  raster_max_z = max_z;
  raster_valid = true;
  if (tree.size() == 0) return;
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  const Position& lo = g.origin();
  const Position hi = g.origin() + g.length();
  const double bx0 = std::max<double>(x0, lo.x()), by0 = std::max<double>(y0, lo.y());
  const double bx1 = std::min<double>(x1, hi.x()), by1 = std::min<double>(y1, hi.y());
  const double bz0 = std::max<double>(z0, min_z), bz1 = std::min<double>(z1, max_z);
  if (!(bx0 < bx1 && by0 < by1 && bz0 <= bz1)) return;
  const double res = tree.getResolution();
  const int band_top = bandTopKey();
  for (auto it = tree.begin_leafs_bbx(octomap::point3d(bx0, by0, bz0),
                                      octomap::point3d(bx1, by1, bz1)),
            end = tree.end_leafs_bbx();
       it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    // A leaf larger than a voxel (pruned) covers a block of voxels; its top voxel (within
    // the band) is the top of each of its columns.
    const double inner = 0.5 * (it.getSize() - res);  // leaf centre to its outer voxels' centres
    const int kz = std::min<int>(tree.coordToKey(it.getZ() + inner), band_top);
    if (kz < bandBottomKey() ||
        tree.keyToCoord(static_cast<octomap::key_type>(kz)) < it.getZ() - inner - 1e-9)
      continue;
    const CellRange cells =
        keys.cells(tree.coordToKey(it.getX() - inner), tree.coordToKey(it.getX() + inner),
                   tree.coordToKey(it.getY() - inner), tree.coordToKey(it.getY() + inner));
    for (int r = cells.r0; r <= cells.r1; ++r)
      for (int c = cells.c0; c <= cells.c1; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * g.cols() + c;
        if (top_key[i] >= kz) continue;
        top_key[i] = kz;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(keys.col_key[c]),
                                     static_cast<octomap::key_type>(keys.row_key[r]),
                                     static_cast<octomap::key_type>(kz));
        raster.data().data()[i] = surfaceHeight(key);
      }
  }
}

void GlobalMap::Impl::WindowKeys::build(const GridGeometry& g, const octomap::OcTree& tree) {
  col_key.resize(static_cast<std::size_t>(g.cols()));
  row_key.resize(static_cast<std::size_t>(g.rows()));
  for (int c = 0; c < g.cols(); ++c)
    col_key[c] = tree.coordToKey(static_cast<double>(g.cellCentre(Index(0, c)).x()));
  for (int r = 0; r < g.rows(); ++r)
    row_key[r] = tree.coordToKey(static_cast<double>(g.cellCentre(Index(r, 0)).y()));
  key_x0 = col_key.front();
  key_y0 = row_key.front();
  const auto invert = [](const std::vector<int>& key, int key0, std::vector<int>& first,
                         std::vector<int>& last) {
    const int span = key.back() - key0 + 1;
    const auto n = static_cast<std::size_t>(span);
    first.assign(n, 0);
    last.assign(n, -1);
    for (int i = static_cast<int>(key.size()) - 1; i >= 0; --i)
      first[static_cast<std::size_t>(key[i] - key0)] = i;
    for (int i = 0; i < static_cast<int>(key.size()); ++i)
      last[static_cast<std::size_t>(key[i] - key0)] = i;
  };
  invert(col_key, key_x0, first_col, last_col);
  invert(row_key, key_y0, first_row, last_row);
}

GlobalMap::Impl::CellRange GlobalMap::Impl::WindowKeys::cells(int kx0, int kx1, int ky0,
                                                              int ky1) const {
  kx0 = std::max(kx0 - key_x0, 0), kx1 = std::min(kx1 - key_x0, keysX() - 1);
  ky0 = std::max(ky0 - key_y0, 0), ky1 = std::min(ky1 - key_y0, keysY() - 1);
  if (kx0 > kx1 || ky0 > ky1) return CellRange();
  return CellRange{
      first_row[static_cast<std::size_t>(ky0)], last_row[static_cast<std::size_t>(ky1)],
      first_col[static_cast<std::size_t>(kx0)], last_col[static_cast<std::size_t>(kx1)]};
}

void GlobalMap::Impl::updateColumn(octomap::key_type kx, octomap::key_type ky, int hit_top) {
  const CellRange cells = keys.cells(kx, kx, ky, ky);
  if (cells.empty()) return;
  const int from =
      std::max(top_key[static_cast<std::size_t>(cells.r0) * raster.cols() + cells.c0], hit_top);
  if (from < 0) return;  // nothing was occupied and nothing was hit
  int top = -1;
  const int bottom = bandBottomKey();
  for (int kz = std::min(from, bandTopKey()); kz >= bottom; --kz) {
    const octomap::OcTreeNode* node =
        tree.search(octomap::OcTreeKey(kx, ky, static_cast<octomap::key_type>(kz)));
    if (node && tree.isNodeOccupied(node)) {
      top = kz;
      break;
    }
  }
  writeColumn(kx, ky, top);
}

void GlobalMap::Impl::writeColumn(octomap::key_type kx, octomap::key_type ky, int top,
                                  float height) {
  const CellRange cells = keys.cells(kx, kx, ky, ky);
  const float h =
      top < 0 ? HeightGrid::kUnknown
      : !std::isnan(height)
          ? height
          : surfaceHeight(octomap::OcTreeKey(kx, ky, static_cast<octomap::key_type>(top)));
  for (int r = cells.r0; r <= cells.r1; ++r)
    for (int c = cells.c0; c <= cells.c1; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * raster.cols() + c;
      top_key[i] = top;
      raster.data().data()[i] = h;
    }
}

}  // namespace predmap

#ifndef PCL_NO_PRECOMPILE
#define PCL_INSTANTIATE_GlobalMapInsertCloud(T)                               \
  template void predmap::GlobalMap::insertCloud<T>(const pcl::PointCloud<T>&, \
                                                   const Eigen::Isometry3f&, double);
PCL_INSTANTIATE(GlobalMapInsertCloud, PCL_XYZ_POINT_TYPES)
#endif
