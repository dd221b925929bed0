// predmap_eval_camera: how the camera path segments the floor on a simulated PCD sequence
// with ground truth (predmap_sim's output, e.g. the bundled pcd/fig5).
// Usage: predmap_eval_camera SEQ_DIR [--no-hole-filling] [--no-online-map] [--min-floor PERCENT]
//        [--min-known PERCENT] [--max-segments N]   (the bars make it a test: exit 1 when
//        the means miss them)
// Per frame, over the ground-truth floor cells inside the camera's footprint (the cell
// centre projects into the image at a range <= the camera's 4.5 m): the share that is
// known (measured or filled), the share in the largest planar segment, and the number of
// segments. The footprint includes the floor in the shadows of objects, which only a
// global map can fill; the last three columns are over the cells the frame's camera sees
// (the pixel's return at the cell's depth): what a frame can give by itself.
#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>

#include <pcl/point_types.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace predmap;

namespace {

std::vector<std::pair<double, Eigen::Isometry3f>> readPoses(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::pair<double, Eigen::Isometry3f>> poses;
  double t, x, y, z, qx, qy, qz, qw;
  while (in >> t >> x >> y >> z >> qx >> qy >> qz >> qw) {
    Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
    T.translation() = Eigen::Vector3f(x, y, z);
    T.linear() = Eigen::Quaternionf(qw, qx, qy, qz).normalized().toRotationMatrix();
    poses.emplace_back(t, T);
  }
  return poses;
}

// Whether the map point p is inside the camera's image and range (and at which pixel).
bool inFootprint(const Eigen::Vector3f& p, const Eigen::Isometry3f& camera,
                 const sim::CameraIntrinsics& k, int* pu = nullptr, int* pv = nullptr,
                 float* depth = nullptr) {
  const Eigen::Vector3f q = camera.inverse() * p;  // optical frame: z forward
  if (q.z() <= 0.f || q.norm() > k.max_range || q.norm() < k.min_range) return false;
  const float u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
  if (!(u >= 0.f && u < k.width && v >= 0.f && v < k.height)) return false;
  if (pu) *pu = static_cast<int>(u), *pv = static_cast<int>(v), *depth = q.z();
  return true;
}

// Whether the camera sees the floor point at pixel (u, v) of depth z: the pixel's return
// lies at the point's depth, not in front of it (an object's shadow) nor missing. The
// tolerance: 4 sigma of the simulated noise (0.002 z^2) plus a cell's worth of the ray.
bool seen(const pcl::PointCloud<pcl::PointXYZ>& cloud, int u, int v, float z) {
  if (!cloud.isOrganized() || u < 0 || v < 0 || u >= static_cast<int>(cloud.width) ||
      v >= static_cast<int>(cloud.height))
    return false;
  const float m = cloud.at(u, v).z;
  return std::isfinite(m) && m > z - (0.008f * z * z + 0.05f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s SEQ_DIR [--no-hole-filling] [--no-online-map] [bars]\n",
                 argv[0]);
    return 2;
  }
  try {
    const fs::path dir(argv[1]);
    PipelineConfig config;
    double min_floor = 0.0, min_known = 0.0, max_segments = 1e9;
    for (int a = 2; a < argc; ++a) {
      if (!std::strcmp(argv[a], "--no-hole-filling"))
        config.hole_filling.max_gap = 0;
      else if (!std::strcmp(argv[a], "--no-online-map"))
        config.mapping.enabled = false;
      else if (!std::strcmp(argv[a], "--min-known") && a + 1 < argc)
        min_known = std::stod(argv[++a]);
      else if (!std::strcmp(argv[a], "--min-floor") && a + 1 < argc)
        min_floor = std::stod(argv[++a]);
      else if (!std::strcmp(argv[a], "--max-segments") && a + 1 < argc)
        max_segments = std::stod(argv[++a]);
      else
        throw Error(std::string("unknown argument '") + argv[a] + "'");
    }
    Pipeline pipeline(config);
    const auto poses = readPoses(dir / "poses.txt");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    double sum_known = 0, sum_floor = 0, sum_segments = 0;
    int frames = 0;
    // Also over the floor cells the camera sees in that frame (not in an object's shadow):
    // what the frame itself can give, without a global map that saw the shadows before.
    double sum_visible = 0, sum_known_visible = 0, sum_floor_visible = 0;
    std::printf(
        "frame  footprint  known  floor_planar  segments  visible  known_of_visible  "
        "floor_of_visible\n");
    for (std::size_t i = 0; i < files.size() && i < poses.size(); ++i) {
      auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      loadPcd(files[i].string(), *cloud);
      const sim::CameraIntrinsics k =
          cloud->width == 320 ? sim::CameraIntrinsics::qvga() : sim::CameraIntrinsics();
      pipeline.update<pcl::PointXYZ>(cloud, poses[i].second, poses[i].first);
      char name[64];
      std::snprintf(name, sizeof name, "labels_%04zu.pcd", i);
      pcl::PointCloud<pcl::PointXYZL> truth;
      loadPcd((dir / "ground_truth" / name).string(), truth);
      const SegmentationResult& seg = pipeline.segmentation();
      const Segment* floor = seg.largestPlanar();
      const GridGeometry& g = config.grid;
      if (truth.size() != g.size()) throw Error("ground truth grid does not match the pipeline's");
      long footprint = 0, known = 0, planar = 0, visible = 0, known_v = 0, planar_v = 0;
      for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
          const pcl::PointXYZL& t = truth[static_cast<std::size_t>(r) * g.cols() + c];
          if (t.label != 0 || !std::isfinite(t.z)) continue;
          int u = 0, v = 0;
          float z = 0.f;
          if (!inFootprint(Eigen::Vector3f(t.x, t.y, t.z), poses[i].second, k, &u, &v, &z))
            continue;
          ++footprint;
          const bool is_known = std::isfinite(pipeline.heights()(r, c));
          const bool is_floor = floor && seg.labels(r, c) == floor->id;
          known += is_known, planar += is_floor;
          if (seen(*cloud, u, v, z)) ++visible, known_v += is_known, planar_v += is_floor;
        }
      const auto pct = [](long a, long b) { return b ? 100.0 * a / b : 0.0; };
      const double fk = pct(known, footprint), fp = pct(planar, footprint);
      const double vis = pct(visible, footprint), kv = pct(known_v, visible),
                   pv = pct(planar_v, visible);
      std::printf("%5zu  %9ld  %5.1f%%  %11.1f%%  %8zu  %6.1f%%  %15.1f%%  %15.1f%%\n", i,
                  footprint, fk, fp, seg.segments.size(), vis, kv, pv);
      if (i >= 3) {
        sum_known += fk, sum_floor += fp, sum_segments += seg.segments.size(), ++frames;
        sum_visible += vis, sum_known_visible += kv, sum_floor_visible += pv;
      }
    }
    if (!frames) throw Error("fewer than 4 frames");
    const double floor = sum_floor / frames, segments = sum_segments / frames,
                 known = sum_known / frames;
    std::printf("frames 3..: mean known %.1f%%, floor planar %.1f%%, segments %.0f\n", known, floor,
                segments);
    std::printf(
        "frames 3..: seen by the frame's camera %.1f%% of the footprint; of those, known %.1f%%, "
        "floor planar %.1f%%\n",
        sum_visible / frames, sum_known_visible / frames, sum_floor_visible / frames);
    if (floor < min_floor || known < min_known || segments > max_segments) {
      std::printf(
          "FAIL: below the bars (floor planar >= %.1f%%, known >= %.1f%%, segments <= %.0f)\n",
          min_floor, min_known, max_segments);
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "predmap_eval_camera: error: %s\n", e.what());
    return 2;
  }
}
