// predmap_eval_camera: how the camera path segments the floor on a simulated PCD sequence
// with ground truth (predmap_sim's output, e.g. the bundled pcd/fig5).
// Usage: predmap_eval_camera SEQ_DIR [--no-hole-filling] [--no-online-map] [--min-floor PERCENT]
//        [--min-known PERCENT] [--max-segments N]   (the bars make it a test: exit 1 when
//        the means miss them)
// Per frame, over the ground-truth floor cells inside the camera's footprint (the cell
// centre projects into the image at a range <= the camera's 4.5 m): the share that is
// known (measured or filled), the share in the largest planar segment, and the number of
// segments. The footprint includes the floor in the shadows of objects, which only a
// global map can fill.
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

// Whether the map point p is inside the camera's image and range.
bool inFootprint(const Eigen::Vector3f& p, const Eigen::Isometry3f& camera,
                 const sim::CameraIntrinsics& k) {
  const Eigen::Vector3f q = camera.inverse() * p;  // optical frame: z forward
  if (q.z() <= 0.f || q.norm() > k.max_range || q.norm() < k.min_range) return false;
  const float u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
  return u >= 0.f && u < k.width && v >= 0.f && v < k.height;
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
    std::printf("frame  footprint  known  floor_planar  segments\n");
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
      long footprint = 0, known = 0, planar = 0;
      for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
          const pcl::PointXYZL& t = truth[static_cast<std::size_t>(r) * g.cols() + c];
          if (t.label != 0 || !std::isfinite(t.z)) continue;
          if (!inFootprint(Eigen::Vector3f(t.x, t.y, t.z), poses[i].second, k)) continue;
          ++footprint;
          known += std::isfinite(pipeline.heights()(r, c));
          planar += floor && seg.labels(r, c) == floor->id;
        }
      const double fk = footprint ? 100.0 * known / footprint : 0,
                   fp = footprint ? 100.0 * planar / footprint : 0;
      std::printf("%5zu  %9ld  %5.1f%%  %11.1f%%  %8zu\n", i, footprint, fk, fp,
                  seg.segments.size());
      if (i >= 3) sum_known += fk, sum_floor += fp, sum_segments += seg.segments.size(), ++frames;
    }
    if (!frames) throw Error("fewer than 4 frames");
    const double floor = sum_floor / frames, segments = sum_segments / frames,
                 known = sum_known / frames;
    std::printf("frames 3..: mean known %.1f%%, floor planar %.1f%%, segments %.0f\n", known, floor,
                segments);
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
