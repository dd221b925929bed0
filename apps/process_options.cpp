#include "process_options.h"

#include "cli.h"
#include "input_files.h"

#include <predmap/common/error.h>
#include <predmap/pipeline/pipeline.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace predmap_apps {

void printProcessHelp(const char* argv0) {
  std::printf(
      "Usage: %s INPUT --out DIR [options]\n"
      "Runs predmap's whole cycle on a PCD file, or on a directory of PCDs processed in name\n"
      "order as a sequence, and writes the segmented height map and the prediction maps.\n\n"
      "  INPUT                  a PCD file or a directory of .pcd files\n"
      "  --out DIR              output directory (created)\n"
      "Sensor pose (map frame; the first that applies):\n"
      "  --poses FILE           'stamp x y z qx qy qz qw' per line, one per input file (as\n"
      "                         predmap_sim writes poses.txt); also gives the time stamps\n"
      "  --pose x y z roll pitch yaw   one pose for every frame (metres, radians; also x,y,z,r,p,y)\n"
      "  --level                estimate a level pose from the dominant plane (the floor)\n"
      "  default                the PCD's VIEWPOINT\n"
      "Time stamps:\n"
      "  --fps F                frame i at i / F seconds (default 30; ignored with --poses)\n"
      "Grid:\n"
      "  --rows N --cols N      grid size in cells (default 200 x 200)\n"
      "  --resolution R         cell size, m (default 0.02)\n"
      "  --origin x y           map position of the grid's minimum corner (default 0.5 -2)\n"
      "  --band min max         keep points with min <= z <= max in the map frame (default -1 2.5)\n"
      "  --no-median            skip the 3x3 median filter\n"
      "%s"
      "Segmentation:\n"
      "  --seed-angle DEG       seed test angle (default 22)\n"
      "  --grow-angle DEG       growing test angle (default 28)\n"
      "  --max-slope DEG        steepest planar surface (default 42)\n"
      "  --max-deviation M      planar segments' largest plane deviation (default 0.02)\n"
      "  --min-planar-cells N   smaller regions are non-planar (default 50)\n"
      "Objects and tracking:\n"
      "  --min-area M2 --max-area M2   object size range (default 0.005 1.5)\n"
      "  --min-height M         objects rise this far above the floor (default 0.03)\n"
      "  --static-distance M    tracks that move less are static (default 0.03)\n"
      "Prediction maps:\n"
      "  --maps K               predicted maps (default 20)\n"
      "  --time-step S          seconds between maps (default 0.5)\n"
      "  --inflation M          edge distances are capped here (default 0.15)\n"
      "  --uncertainty-scale F  footprint growth per unit of motion uncertainty (default 1;\n"
      "                         0 = the paper's footprints)\n"
      "Input errors:\n"
      "  --stop-on-bad-frame    stop at the first unreadable frame (default: skip it, say why\n"
      "                         on stderr, and list it under \"skipped\" in summary.json)\n"
      "Output:\n"
      "  --save-maps            also write each frame's prediction maps, frame_NNNN/maps.bin\n"
      "                         (PredictionMapSet::save; predmap_plan --maps plans on them)\n"
      "  -h, --help             this text\n\n"
      "Writes per frame DIR/frame_NNNN/:\n"
      "  grid.pcd         organized PointXYZL: x, y the cell centre, z the height (NaN\n"
      "                   unknown), label the segment id (0 none)\n"
      "  segments.json    grid geometry; segments (id, class, cells, centroid, plane,\n"
      "                   deviation); objects (track id, segments, centroid, static/dynamic,\n"
      "                   motion model and parameters, predicted positions at each map time)\n"
      "  height.png       heights (low blue to high yellow, unknown black)\n"
      "  classes.png      planar green, non-planar red, unknown black\n"
      "  edges.png        the classes darkened towards segment edges (inflation radius)\n"
      "  predictions.png  predicted footprints over the horizon: red now to blue at the end\n"
      "  maps.bin         with --save-maps: the prediction maps (docs/usage.md, \"Saved maps\")\n"
      "and DIR/summary.json: \"complete\", every frame's stage times (ms), the skipped frames\n"
      "with the reason, and \"error\" if the run failed. Every file is written under a\n"
      "temporary name and renamed, so none is ever left half-written. Progress goes to stderr.\n"
      "Exit status: 0 on success, 2 on bad arguments or unreadable input (one-line error).\n",
      argv0, kMappingHelp);
}

namespace {

Eigen::Isometry3f poseFromXyzRpy(const std::vector<double>& v) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.translation() = Eigen::Vector3f(v[0], v[1], v[2]);
  T.linear() = (Eigen::AngleAxisf(v[5], Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(v[4], Eigen::Vector3f::UnitY()) *
                Eigen::AngleAxisf(v[3], Eigen::Vector3f::UnitX()))
                   .toRotationMatrix();
  return T;
}

std::vector<fs::path> inputFiles(const std::string& input) {
  if (isDirectory(input)) return pcdFilesIn(input, "INPUT directory");
  if (isRegularFile(input)) return {fs::path(input)};
  throw predmap::Error("INPUT '" + input.substr(0, 200) + "' is neither a file nor a directory");
}

}  // namespace

std::vector<StampedPose> readPosesFile(const std::string& path) {
  if (!isRegularFile(path))
    throw predmap::Error("the poses file '" + path.substr(0, 200) + "' is not a regular file");
  std::ifstream in(path);
  if (!in) throw predmap::Error("cannot read the poses file '" + path + "'");
  std::vector<StampedPose> poses;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#')
      continue;
    std::istringstream s(line);
    double v[8];
    std::string rest;
    bool ok = true;
    for (double& x : v) ok = ok && static_cast<bool>(s >> x) && std::isfinite(x);
    if (!ok || (s >> rest))
      throw predmap::Error("poses file '" + path + "' line " + std::to_string(n) +
                           ": expected 'stamp x y z qx qy qz qw' with finite numbers");
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-6) throw predmap::Error("poses file '" + path + "' line " + std::to_string(n) + ": zero quaternion");
    if (!poses.empty() && !(v[0] > poses.back().stamp))
      throw predmap::Error("poses file '" + path + "' line " + std::to_string(n) + ": stamp " + std::to_string(v[0]) +
                           " does not increase");
    StampedPose p;
    p.stamp = v[0];
    p.pose.translation() = Eigen::Vector3f(v[1], v[2], v[3]);
    p.pose.linear() = q.normalized().cast<float>().toRotationMatrix();
    poses.push_back(p);
  }
  return poses;
}

bool parseProcessOptions(int argc, char** argv, Options& o) {
  if (argc < 2) throw predmap::Error("no INPUT given (a PCD file or a directory); see --help");
  std::string input, poses_file;
  int rows = 200, cols = 200;
  double resolution = 0.02;
  Eigen::Vector2f origin(0.5f, -2.f);
  predmap::PipelineConfig& c = o.config;
  // Every number has a range that keeps a run finite and every stage's work bounded.
  struct Scalar {
    double min, max;
    std::function<void(double)> set;
  };
  const std::map<std::string, Scalar> scalars = {
      {"--fps", {0.01, 1000, [&](double v) { o.fps = v; }}},
      {"--resolution", {0.001, 1.0, [&](double v) { resolution = v; }}},
      {"--seed-angle", {0, 90, [&](double v) { c.segmentation.seed_angle_deg = v; }}},
      {"--grow-angle", {0, 90, [&](double v) { c.segmentation.grow_angle_deg = v; }}},
      {"--max-slope", {0, 90, [&](double v) { c.segmentation.max_slope_deg = v; }}},
      {"--max-deviation", {0, 1, [&](double v) { c.segmentation.max_deviation = v; }}},
      {"--min-area", {0, 1e4, [&](double v) { c.detection.min_area = v; }}},
      {"--max-area", {0, 1e4, [&](double v) { c.detection.max_area = v; }}},
      {"--min-height", {0, 10, [&](double v) { c.detection.min_height = v; }}},
      {"--static-distance", {0, 100, [&](double v) { c.motion.static_distance = v; }}},
      {"--time-step", {0.01, 60, [&](double v) { c.prediction.time_step = v; }}},
      {"--inflation", {0, 10, [&](double v) { c.prediction.inflation_radius = v; }}},
      {"--uncertainty-scale", {0, 100, [&](double v) { c.prediction.uncertainty_scale = v; }}},
  };
  struct Count {
    long long min, max;
    std::function<void(long long)> set;
  };
  const std::map<std::string, Count> counts = {
      {"--rows", {1, 10000, [&](long long v) { rows = static_cast<int>(v); }}},
      {"--cols", {1, 10000, [&](long long v) { cols = static_cast<int>(v); }}},
      {"--min-planar-cells", {1, 10000000, [&](long long v) { c.segmentation.min_planar_cells = static_cast<int>(v); }}},
      {"--maps", {0, predmap::PredictionMapSet::kMaxMaps - 1, [&](long long v) { c.prediction.maps = static_cast<int>(v); }}},
  };
  constexpr double kFar = 1e6;  // metres: any real map lies inside
  for (ArgReader args(argc, argv); !args.done();) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") return false;
    if (auto it = scalars.find(a); it != scalars.end()) {
      it->second.set(args.number(a, it->second.min, it->second.max));
    } else if (auto ct = counts.find(a); ct != counts.end()) {
      ct->second.set(args.integer(a, ct->second.min, ct->second.max));
    } else if (a == "--out") {
      o.out = args.value(a);
    } else if (a == "--poses") {
      poses_file = args.value(a);
    } else if (parseMappingOption(a, args, o.mapping, c.mapping)) {
    } else if (a == "--pose") {
      o.pose = poseFromXyzRpy(args.numbers(a, 6, -kFar, kFar));
      o.has_pose = true;
    } else if (a == "--origin") {
      const auto v = args.numbers(a, 2, -kFar, kFar);
      origin = Eigen::Vector2f(v[0], v[1]);
    } else if (a == "--band") {
      const auto v = args.numbers(a, 2, -1000, 1000);
      c.min_height = v[0], c.max_height = v[1];
    } else if (a == "--level") {
      o.level = true;
    } else if (a == "--stop-on-bad-frame") {
      o.stop_on_bad_frame = true;
    } else if (a == "--save-maps") {
      o.save_maps = true;
    } else if (a == "--no-median") {
      c.median_filter = false;
    } else if (!a.empty() && a[0] == '-') {
      throw predmap::Error("unknown option '" + a.substr(0, 40) + "'; see --help");
    } else if (input.empty()) {
      input = a;
    } else {
      throw predmap::Error("more than one INPUT given ('" + input + "' and '" + a + "')");
    }
  }
  if (input.empty()) throw predmap::Error("no INPUT given (a PCD file or a directory)");
  if (o.out.empty()) throw predmap::Error("no --out DIR given");
  if (o.has_pose + o.level + !poses_file.empty() > 1)
    throw predmap::Error("choose one of --poses, --pose and --level");
  c.grid = predmap::GridGeometry(origin, static_cast<float>(resolution), rows, cols);  // validates
  predmap::Pipeline check(c);  // validates every stage's parameters now, before any output
  o.files = inputFiles(input);
  if (!poses_file.empty()) {
    o.poses = readPosesFile(poses_file);
    if (o.poses.size() != o.files.size())
      throw predmap::Error("poses file '" + poses_file + "' has " + std::to_string(o.poses.size()) +
                           " poses for " + std::to_string(o.files.size()) + " input files");
  }
  return true;
}

}  // namespace predmap_apps
