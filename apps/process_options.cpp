#include "process_options.h"

#include "cli.h"
#include "input_files.h"
#include "pipeline_options.h"

#include <predmap/common/error.h>
#include <predmap/io/grid_png.h>
#include <predmap/pipeline/pipeline.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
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
      "  --pose x y z roll pitch yaw   one pose for every frame (metres, radians; also "
      "x,y,z,r,p,y)\n"
      "  --level                level each frame on its dominant plane (the floor), one\n"
      "                         pose held while the camera stands still on it\n"
      "  default                the PCD's VIEWPOINT; one that holds no pose is levelled as\n"
      "                         with --level where the cloud is a camera's own (the display\n"
      "                         VIEWPOINT of PCL's OpenNI grabber, or an identity VIEWPOINT\n"
      "                         on an organized cloud whose points lie on its pixels' rays),\n"
      "                         else the cloud is taken as in the map frame\n"
      "Time stamps:\n"
      "  --fps F                frame i at i / F seconds (ignored with --poses); default: the\n"
      "                         stamps in the file names when every name has one, as PCL's\n"
      "                         grabber writes them (frame_20121214T142255.814212.pcd), else 30\n"
      "%s"
      "  --maps K               predicted maps (default 20)\n"
      "%s"
      "Input errors:\n"
      "  --stop-on-bad-frame    stop at the first unreadable frame (default: skip it, say why\n"
      "                         on stderr, and list it under \"skipped\" in summary.json)\n"
      "Output:\n"
      "  --save-maps            also write each frame's prediction maps, frame_NNNN/maps.bin\n"
      "                         (PredictionMapSet::save; predmap_plan --maps plans on them)\n"
      "  --image-scale K        draw each cell of the PNGs as K x K pixels (1-16, default 1:\n"
      "                         a pixel per cell)\n"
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
      "  objects.png      each detected object in its track's colour over the dimmed classes\n"
      "  maps.bin         with --save-maps: the prediction maps (docs/usage.md, \"Saved maps\")\n"
      "and DIR/summary.json: \"complete\", every frame's stage times (ms), the skipped frames\n"
      "with the reason, and \"error\" if the run failed. Every file is written under a\n"
      "temporary name and renamed, so none is ever left half-written. Progress goes to stderr.\n"
      "Exit status: 0 on success, 2 on bad arguments or unreadable input (one-line error).\n",
      argv0, kPipelineHelp, kMappingHelp);
}

namespace {

Eigen::Isometry3f poseFromXyzRpy(const std::vector<double>& v) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.translation() = Eigen::Vector3f(v[0], v[1], v[2]);
  T.linear() = (Eigen::AngleAxisf(v[5], Eigen::Vector3f::UnitZ()) *
                Eigen::AngleAxisf(v[4], Eigen::Vector3f::UnitY()) *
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
    if (line.find_first_not_of(" \t\r") == std::string::npos ||
        line[line.find_first_not_of(" \t")] == '#')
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
    if (q.norm() < 1e-6)
      throw predmap::Error("poses file '" + path + "' line " + std::to_string(n) +
                           ": zero quaternion");
    if (!poses.empty() && !(v[0] > poses.back().stamp))
      throw predmap::Error("poses file '" + path + "' line " + std::to_string(n) + ": stamp " +
                           std::to_string(v[0]) + " does not increase");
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
  GridOptions grid;
  predmap::PipelineConfig& c = o.config;
  constexpr double kFar = 1e6;  // metres: any real map lies inside
  for (ArgReader args(argc, argv); !args.done();) {
    const std::string a = args.next();
    if (a == "-h" || a == "--help") return false;
    if (parsePipelineOption(a, args, grid, c) || parseMappingOption(a, args, o.mapping, c.mapping))
      continue;
    if (a == "--fps") {
      o.fps = args.number(a, 0.01, 1000);
      o.fps_given = true;
    } else if (a == "--maps") {
      c.prediction.maps =
          static_cast<int>(args.integer(a, 0, predmap::PredictionMapSet::kMaxMaps - 1));
    } else if (a == "--out") {
      o.out = args.value(a);
    } else if (a == "--poses") {
      poses_file = args.value(a);
    } else if (a == "--pose") {
      o.pose = poseFromXyzRpy(args.numbers(a, 6, -kFar, kFar));
      o.has_pose = true;
    } else if (a == "--level") {
      o.level = true;
    } else if (a == "--stop-on-bad-frame") {
      o.stop_on_bad_frame = true;
    } else if (a == "--save-maps") {
      o.save_maps = true;
    } else if (a == "--image-scale") {
      o.image_scale = static_cast<int>(args.integer(a, 1, predmap::kMaxImageScale));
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
  o.origin_given = grid.origin_given;
  // Validates every stage's parameters now, before any output.
  finishPipelineOptions(grid, o.mapping, c);
  o.files = inputFiles(input);
  if (!poses_file.empty()) {
    o.poses = readPosesFile(poses_file);
    if (o.poses.size() != o.files.size())
      throw predmap::Error("poses file '" + poses_file + "' has " + std::to_string(o.poses.size()) +
                           " poses for " + std::to_string(o.files.size()) + " input files");
  } else if (!o.fps_given) {
    o.stamps = stampsFromFileNames(o.files);
  }
  return true;
}

}  // namespace predmap_apps
