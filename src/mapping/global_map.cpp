// GlobalMap: construction, files and offline insertion of clouds (the height raster is in
// global_map_raster.cpp, online integration in global_map_integration.cpp).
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
  // Saturation depends on the model.
  impl_->surface.forEach([](const octomap::OcTreeKey&, Impl::Surface& s) { s.hits = 0; });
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
  // OctoMap's rays may have missed any of them.
  impl_->surface.forEach([](const octomap::OcTreeKey&, Impl::Surface& s) { s.hits = 0; });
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
//   "predmap-surface-heights 3 N\n" then N records of kx, ky, kz (uint16), z (float32),
//   n (uint8), beside (uint64, Surface::beside), below_z (float32, NaN if none), below_n
//   (uint8), unseen (uint64, Surface::unseen).
// Version 2 (before Surface::unseen) has no unseen: its voxels show their height on every
// sub-cell not measured below them. Version 1 (before Surface::beside) has neither: its
// voxels cover their columns whole.
namespace {
constexpr const char* kSurfaceTag = "predmap-surface-heights";
constexpr std::size_t kSurfaceRecordV1 = 3 * sizeof(std::uint16_t) + sizeof(float) + 1;
constexpr std::size_t kSurfaceRecordV2 =
    kSurfaceRecordV1 + sizeof(std::uint64_t) + sizeof(float) + 1;
constexpr std::size_t kSurfaceRecord = kSurfaceRecordV2 + sizeof(std::uint64_t);
}  // namespace

void GlobalMap::Impl::writeSurfaces(std::ostream& out) const {
  out << kSurfaceTag << " 3 " << surface.size() << "\n";
  // In key order, so that the same map always gives the same bytes.
  std::vector<std::pair<octomap::OcTreeKey, Surface>> sorted;
  sorted.reserve(surface.size());
  surface.forEach(
      [&](const octomap::OcTreeKey& key, const Surface& s) { sorted.emplace_back(key, s); });
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return std::lexicographical_compare(&a.first.k[0], &a.first.k[0] + 3, &b.first.k[0],
                                        &b.first.k[0] + 3);
  });
  for (const auto& [key, s] : sorted) {
    char rec[kSurfaceRecord];
    const std::uint16_t k[3] = {key[0], key[1], key[2]};
    std::memcpy(rec, k, sizeof k);
    std::memcpy(rec + sizeof k, &s.z, sizeof s.z);
    rec[kSurfaceRecordV1 - 1] = static_cast<char>(s.n);
    std::memcpy(rec + kSurfaceRecordV1, &s.beside, sizeof s.beside);
    std::memcpy(rec + kSurfaceRecordV1 + 8, &s.below_z, sizeof s.below_z);
    rec[kSurfaceRecordV2 - 1] = static_cast<char>(s.below_n);
    std::memcpy(rec + kSurfaceRecordV2, &s.unseen, sizeof s.unseen);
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
  if (!in || version < 1 || version > 3 || n < 0)
    throw Error(what + "the measured-height block's header is corrupt");
  const std::size_t record = version == 1   ? kSurfaceRecordV1
                             : version == 2 ? kSurfaceRecordV2
                                            : kSurfaceRecord;
  in.get();  // the newline
  const std::streamoff here = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff left = in.tellg() - here;
  in.seekg(here);
  if (static_cast<unsigned long long>(n) * record > static_cast<unsigned long long>(left))
    throw Error(what + "the measured-height block is truncated (" + std::to_string(n) +
                " records declared)");
  const double res = tree.getResolution();
  for (long long i = 0; i < n; ++i) {
    char rec[kSurfaceRecord];
    in.read(rec, static_cast<std::streamsize>(record));
    std::uint16_t k[3];
    float z;
    std::memcpy(k, rec, sizeof k);
    std::memcpy(&z, rec + sizeof k, sizeof z);
    const int count = static_cast<unsigned char>(rec[kSurfaceRecordV1 - 1]);
    Surface s;
    s.z = z;
    s.n = static_cast<std::int16_t>(count);
    if (version >= 2) {
      std::memcpy(&s.beside, rec + kSurfaceRecordV1, sizeof s.beside);
      std::memcpy(&s.below_z, rec + kSurfaceRecordV1 + 8, sizeof s.below_z);
      s.below_n = static_cast<unsigned char>(rec[kSurfaceRecordV2 - 1]);
    }
    if (version >= 3) std::memcpy(&s.unseen, rec + kSurfaceRecordV2, sizeof s.unseen);
    const octomap::OcTreeKey key(k[0], k[1], k[2]);
    // A measured height lies in its voxel, a surface below it under its voxel's top (and
    // wherever a cell was measured below it, there is one); anything else is corrupt.
    const bool below_ok = std::isnan(s.below_z) ? s.beside == 0 && s.below_n == 0
                                                : s.below_z < z + 0.5 * res && s.below_n >= 1 &&
                                                      s.below_n <= kMaxSurfaceSamples;
    // A sub-cell no measurement reached was not measured below the voxel either, and some
    // measurement reached the voxel.
    const bool unseen_ok = (s.unseen & s.beside) == 0 && s.unseen != ~std::uint64_t{0};
    if (!std::isfinite(z) || std::abs(z - tree.keyToCoord(key[2])) > 0.5 * res + 1e-4 ||
        count < 1 || count > kMaxSurfaceSamples || !below_ok || !unseen_ok)
      throw Error(what + "measured-height record " + std::to_string(i) + " is corrupt");
    surface[key] = s;
  }
}

GlobalMap::Impl::Surface& GlobalMap::Impl::addSurfaceSample(const octomap::OcTreeKey& key,
                                                            float z) {
  Surface& s = surface[key];
  s.n = static_cast<std::int16_t>(std::min(s.n + 1, kMaxSurfaceSamples));
  s.z += (z - s.z) / static_cast<float>(s.n);
  return s;
}

void GlobalMap::Impl::addBeside(Surface& s, const Beside& b) {
  s.beside = (s.beside | b.below_cells) & ~b.near_cells;  // each sub-cell as last measured
  // s.n == 1: the voxel's first measurement; later ones only clear sub-cells (what an
  // earlier view saw is not hidden by a later shadow).
  const std::uint64_t reached = b.near_cells | b.below_cells;
  s.unseen = (s.n == 1 ? b.shadow_cells : s.unseen) & ~reached;
  if (b.below_n == 0) return;
  const float below = b.below_sum / static_cast<float>(b.below_n);
  s.below_n = static_cast<std::int16_t>(std::min(s.below_n + 1, kMaxSurfaceSamples));
  s.below_z = s.below_n == 1 ? below : s.below_z + (below - s.below_z) / s.below_n;
}

int GlobalMap::Impl::saturatingHits() const {
  const double range =
      octomap::logodds(tree.getClampingThresMax()) - octomap::logodds(tree.getClampingThresMin());
  return static_cast<int>(std::ceil(range / octomap::logodds(tree.getProbHit())));
}

}  // namespace predmap

#ifndef PCL_NO_PRECOMPILE
#define PCL_INSTANTIATE_GlobalMapInsertCloud(T)                               \
  template void predmap::GlobalMap::insertCloud<T>(const pcl::PointCloud<T>&, \
                                                   const Eigen::Isometry3f&, double);
PCL_INSTANTIATE(GlobalMapInsertCloud, PCL_XYZ_POINT_TYPES)
#endif
