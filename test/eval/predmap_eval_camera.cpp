// predmap_eval_camera: how the camera path segments the floor on a simulated PCD sequence
// with ground truth (predmap_sim's output, e.g. the bundled pcd/fig5).
// Usage: predmap_eval_camera SEQ_DIR [--global-map FILE] [--no-hole-filling] [--no-online-map]
//        [--miss-image FILE.png] [--min-floor PERCENT] [--min-floor-untouched PERCENT]
//        [--min-known PERCENT] [--max-segments N]   (the bars make it a test: exit 1 when
//        the means miss them)
// Per frame, over the ground-truth floor cells inside the camera's footprint (the cell
// centre projects into the image at a range <= the camera's 4.5 m): the share that is
// known (measured or filled), the share in the largest planar segment, and the number of
// segments. The footprint includes the floor in the shadows of objects, which only a
// global map can fill; the next three columns are over the cells the frame's camera sees
// (the pixel's return at the cell's depth): what a frame can give by itself. The last,
// over the footprint's floor cells that no object touches (by the objects' outlines in
// ground_truth.json, not only by the cell centres of the label grid): the cells an object
// covers in part hold its points, so a height map that keeps each cell's highest point
// rightly gives them the object's height, and a foot there would touch the object.
// --miss-image draws the last frame's footprint floor: green in the floor segment, blue in
// another planar segment, red non-planar, yellow unknown; grey the truth's objects, light
// grey the floor cells outside the floor segment that an object covers in part.
#include <predmap/common/error.h>
#include <predmap/io/grid_png.h>
#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>

#include <pcl/point_types.h>

#include <json/json.h>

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

// An object's outline on the floor in one frame: a convex polygon, or a circle (x, y, r).
struct Outline {
  std::vector<Eigen::Vector2f> polygon;
  Eigen::Vector3f circle{0.f, 0.f, -1.f};
};

// Per frame, the objects' outlines from predmap_sim's ground_truth.json.
std::vector<std::vector<Outline>> readOutlines(const fs::path& file) {
  std::ifstream in(file);
  Json::Value root;
  Json::CharReaderBuilder reader;
  std::string errors;
  if (!in || !Json::parseFromStream(reader, in, &root, &errors))
    throw Error("cannot read the objects' outlines from " + file.string() + " " + errors);
  std::vector<std::vector<Outline>> frames;
  for (const Json::Value& frame : root["frames_data"]) {
    std::vector<Outline>& outlines = frames.emplace_back();
    for (const Json::Value& object : frame["objects"]) {
      const Json::Value& f = object["footprint"];
      Outline& o = outlines.emplace_back();
      if (f.isMember("circle"))
        o.circle = Eigen::Vector3f(f["circle"][0].asFloat(), f["circle"][1].asFloat(),
                                   f["circle"][2].asFloat());
      for (const Json::Value& v : f["polygon"])
        o.polygon.emplace_back(v[0].asFloat(), v[1].asFloat());
      if (o.circle.z() < 0.f && o.polygon.size() < 3)
        throw Error(file.string() + ": an object's footprint is neither a circle nor a polygon");
    }
  }
  return frames;
}

// Whether an outline covers any part (more than a touching edge) of the square cell of
// centre q and half side h: a circle by its distance to the square, a convex polygon by
// separating axes (the square's two and the normals of the polygon's edges; a repeated
// vertex's empty edge has none).
bool covers(const Outline& o, const Eigen::Vector2f& q, float h) {
  if (o.circle.z() >= 0.f) {
    const Eigen::Vector2f d = (o.circle.head<2>() - q).cwiseAbs() - Eigen::Vector2f(h, h);
    return d.cwiseMax(0.f).norm() < o.circle.z();
  }
  const auto separated = [&](const Eigen::Vector2f& axis) {
    float lo = INFINITY, hi = -INFINITY;
    for (const Eigen::Vector2f& v : o.polygon) {
      const float x = axis.dot(v - q);
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
    const float reach = h * (std::abs(axis.x()) + std::abs(axis.y()));
    return lo >= reach || hi <= -reach;
  };
  if (separated(Eigen::Vector2f::UnitX()) || separated(Eigen::Vector2f::UnitY())) return false;
  for (std::size_t k = 0; k < o.polygon.size(); ++k) {
    const Eigen::Vector2f e = o.polygon[(k + 1) % o.polygon.size()] - o.polygon[k];
    if (e.squaredNorm() > 0.f && separated(Eigen::Vector2f(-e.y(), e.x()))) return false;
  }
  return true;
}

bool coveredByAny(const std::vector<Outline>& outlines, const Eigen::Vector2f& q, float h) {
  return std::any_of(outlines.begin(), outlines.end(),
                     [&](const Outline& o) { return covers(o, q, h); });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: %s SEQ_DIR [--global-map FILE] [--no-hole-filling] [--no-online-map] [bars]\n",
        argv[0]);
    return 2;
  }
  try {
    const fs::path dir(argv[1]);
    PipelineConfig config;
    double min_floor = 0.0, min_floor_untouched = 0.0, min_known = 0.0, max_segments = 1e9;
    std::string global_map, miss_image;
    for (int a = 2; a < argc; ++a) {
      if (!std::strcmp(argv[a], "--global-map") && a + 1 < argc)
        global_map = argv[++a];
      else if (!std::strcmp(argv[a], "--miss-image") && a + 1 < argc)
        miss_image = argv[++a];
      else if (!std::strcmp(argv[a], "--no-hole-filling"))
        config.hole_filling.max_gap = 0;
      else if (!std::strcmp(argv[a], "--no-online-map"))
        config.mapping.enabled = false;
      else if (!std::strcmp(argv[a], "--min-known") && a + 1 < argc)
        min_known = std::stod(argv[++a]);
      else if (!std::strcmp(argv[a], "--min-floor") && a + 1 < argc)
        min_floor = std::stod(argv[++a]);
      else if (!std::strcmp(argv[a], "--min-floor-untouched") && a + 1 < argc)
        min_floor_untouched = std::stod(argv[++a]);
      else if (!std::strcmp(argv[a], "--max-segments") && a + 1 < argc)
        max_segments = std::stod(argv[++a]);
      else
        throw Error(std::string("unknown argument '") + argv[a] + "'");
    }
    Pipeline pipeline(config);
    if (!global_map.empty())
      pipeline.setGlobalMap(std::make_shared<GlobalMap>(GlobalMap::load(global_map)));
    const auto poses = readPoses(dir / "poses.txt");
    const auto outlines = readOutlines(dir / "ground_truth.json");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    double sum_known = 0, sum_floor = 0, sum_segments = 0;
    int frames = 0;
    // Also over the floor cells the camera sees in that frame (not in an object's shadow):
    // what the frame itself can give, without a global map that saw the shadows before.
    double sum_visible = 0, sum_known_visible = 0, sum_floor_visible = 0, sum_floor_untouched = 0;
    double min_frame_floor = 100.0, min_frame_untouched = 100.0;
    std::size_t max_frame_segments = 0;
    std::printf(
        "frame  footprint  known  floor_planar  segments  visible  known_of_visible  "
        "floor_of_visible  floor_untouched\n");
    if (outlines.size() < std::min(files.size(), poses.size()))
      throw Error("ground_truth.json has fewer frames than the sequence");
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
      long untouched = 0, planar_u = 0;  // the footprint's floor cells no object covers in part
      constexpr int kScale = 3;          // pixels per cell, so that a ring of one cell shows
      RgbImage image{kScale * g.cols(), kScale * g.rows(),
                     std::vector<std::uint8_t>(3 * kScale * kScale * g.size(), 255)};
      const auto paint = [&](int r, int c, std::uint32_t rgb) {
        for (int dy = 0; dy < kScale; ++dy)
          for (int dx = 0; dx < kScale; ++dx) {
            const std::size_t y = static_cast<std::size_t>(kScale * (g.rows() - 1 - r) + dy);
            std::uint8_t* px = &image.rgb[3 * (y * image.width + kScale * c + dx)];
            px[0] = rgb >> 16, px[1] = (rgb >> 8) & 0xff, px[2] = rgb & 0xff;
          }
      };
      for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
          const pcl::PointXYZL& t = truth[static_cast<std::size_t>(r) * g.cols() + c];
          if (t.label != 0) paint(r, c, 0x909090);
          if (t.label != 0 || !std::isfinite(t.z)) continue;
          int u = 0, v = 0;
          float z = 0.f;
          if (!inFootprint(Eigen::Vector3f(t.x, t.y, t.z), poses[i].second, k, &u, &v, &z))
            continue;
          ++footprint;
          const bool is_known = std::isfinite(pipeline.heights()(r, c));
          const bool is_floor = floor && seg.labels(r, c) == floor->id;
          known += is_known, planar += is_floor;
          const bool touched =
              coveredByAny(outlines[i], Eigen::Vector2f(t.x, t.y), 0.5f * g.resolution());
          if (!touched) ++untouched, planar_u += is_floor;
          const std::uint32_t id = seg.labels(r, c);
          const bool other_planar = id != 0 && seg.segments[id - 1].cls == CellClass::Planar;
          paint(r, c,
                !is_known      ? 0xe0c000
                : is_floor     ? 0x30a030
                : touched      ? 0xc8c8c8
                : other_planar ? 0x3060e0
                               : 0xe03030);
          if (seen(*cloud, u, v, z)) ++visible, known_v += is_known, planar_v += is_floor;
        }
      if (!miss_image.empty() && i + 1 == std::min(files.size(), poses.size()))
        savePng(miss_image, image);
      const auto pct = [](long a, long b) { return b ? 100.0 * a / b : 0.0; };
      const double fk = pct(known, footprint), fp = pct(planar, footprint);
      const double vis = pct(visible, footprint), kv = pct(known_v, visible),
                   pv = pct(planar_v, visible);
      const double fu = pct(planar_u, untouched);
      std::printf("%5zu  %9ld  %5.1f%%  %11.1f%%  %8zu  %6.1f%%  %15.1f%%  %15.1f%%  %9.1f%%\n", i,
                  footprint, fk, fp, seg.segments.size(), vis, kv, pv, fu);
      if (i >= 3) {
        sum_known += fk, sum_floor += fp, sum_segments += seg.segments.size(), ++frames;
        sum_visible += vis, sum_known_visible += kv, sum_floor_visible += pv,
            sum_floor_untouched += fu;
        min_frame_floor = std::min(min_frame_floor, fp);
        min_frame_untouched = std::min(min_frame_untouched, fu);
        max_frame_segments = std::max(max_frame_segments, seg.segments.size());
      }
    }
    if (!frames) throw Error("fewer than 4 frames");
    const double floor = sum_floor / frames, segments = sum_segments / frames,
                 known = sum_known / frames;
    std::printf(
        "frames 3..: mean known %.1f%%, floor planar %.1f%% (lowest frame %.1f%%), segments %.0f "
        "(most %zu)\n",
        known, floor, min_frame_floor, segments, max_frame_segments);
    std::printf(
        "frames 3..: seen by the frame's camera %.1f%% of the footprint; of those, known %.1f%%, "
        "floor planar %.1f%%\n",
        sum_visible / frames, sum_known_visible / frames, sum_floor_visible / frames);
    const double untouched = sum_floor_untouched / frames;
    std::printf(
        "frames 3..: floor planar %.1f%% (lowest frame %.1f%%) of the footprint's floor that no "
        "object covers in part\n",
        untouched, min_frame_untouched);
    if (floor < min_floor || untouched < min_floor_untouched || known < min_known ||
        max_frame_segments > max_segments) {
      std::printf(
          "FAIL: below the bars (mean floor planar >= %.1f%%, of the floor no object covers in "
          "part >= %.1f%%, mean known >= %.1f%%, segments <= %.0f in every frame)\n",
          min_floor, min_floor_untouched, min_known, max_segments);
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "predmap_eval_camera: error: %s\n", e.what());
    return 2;
  }
}
