// predmap_sim: render a named scenario with the virtual depth camera into a PCD sequence
// with camera poses, for demos and tests without a camera.
#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>

#include <pcl/console/parse.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace fs = std::filesystem;

namespace {

void printHelp(const char* argv0) {
  std::printf(
      "Usage: %s --scenario NAME --frames N --out DIR [options]\n"
      "  --scenario NAME   one of:",
      argv0);
  for (const auto& n : predmap::sim::scenarioNames()) std::printf(" %s", n.c_str());
  std::printf(
      "\n  --frames N        number of frames (> 0)\n"
      "  --out DIR         output directory (created; must not hold a previous sequence)\n"
      "Options:\n"
      "  --fps F           frame rate (default 30)\n"
      "  --noise SIGMA     Gaussian depth noise, metres at 1 m, growing with z^2 (default 0)\n"
      "  --seed S          random seed (default 1)\n"
      "Writes DIR/cloud_NNNN.pcd (organized PointXYZ in the optical frame, binary_compressed,\n"
      "camera pose in the VIEWPOINT) and DIR/poses.txt (stamp x y z qx qy qz qw per line).\n");
}

struct Options {
  std::string scenario, out;
  int frames = 0;
  float fps = 30.f, noise = 0.f;
  int seed = 1;
};

Options parse(int argc, char** argv) {
  Options o;
  pcl::console::parse_argument(argc, argv, "--scenario", o.scenario);
  pcl::console::parse_argument(argc, argv, "--out", o.out);
  pcl::console::parse_argument(argc, argv, "--frames", o.frames);
  pcl::console::parse_argument(argc, argv, "--fps", o.fps);
  pcl::console::parse_argument(argc, argv, "--noise", o.noise);
  pcl::console::parse_argument(argc, argv, "--seed", o.seed);
  if (o.scenario.empty()) throw predmap::Error("no --scenario given");
  if (o.out.empty()) throw predmap::Error("no --out DIR given");
  if (o.frames <= 0) predmap::detail::throwInvalid("predmap_sim", "--frames", o.frames, "must be > 0");
  if (!(o.fps > 0.f)) predmap::detail::throwInvalid("predmap_sim", "--fps", o.fps, "must be > 0");
  if (!(o.noise >= 0.f)) predmap::detail::throwInvalid("predmap_sim", "--noise", o.noise, "must be >= 0");
  return o;
}

// Writes the whole sequence into a temporary sibling directory and renames it into place
// at the end, so an interrupted or failed run never leaves a half-written DIR behind.
void run(const Options& o) {
  const predmap::sim::Scenario sc = predmap::sim::scenarioByName(o.scenario);
  const fs::path out(o.out);
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw predmap::Error("--out '" + o.out + "' exists and is not an empty directory");
  const fs::path tmp = out.string() + ".partial";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (!fs::create_directories(tmp, ec) || ec)
    throw predmap::Error("cannot create '" + tmp.string() + "': " + ec.message());
  predmap::sim::DepthCamera camera;
  std::ofstream poses(tmp / "poses.txt");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int f = 0; f < o.frames; ++f) {
    const double stamp = f / static_cast<double>(o.fps);
    predmap::sim::DepthNoise noise;
    noise.sigma_quadratic = o.noise;
    noise.seed = static_cast<std::uint32_t>(o.seed) * 7919u + static_cast<std::uint32_t>(f);
    camera.setNoise(noise);
    camera.render(sc.scene, sc.camera_pose, cloud);
    char name[32];
    std::snprintf(name, sizeof name, "cloud_%04d.pcd", f);
    predmap::savePcd((tmp / name).string(), cloud);
    const Eigen::Quaternionf q(sc.camera_pose.linear());
    const Eigen::Vector3f t = sc.camera_pose.translation();
    poses << stamp << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' '
          << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  poses.close();
  if (!poses) throw predmap::Error("cannot write poses.txt in '" + tmp.string() + "'");
  fs::remove(out, ec);  // an empty directory, if any
  fs::rename(tmp, out, ec);
  if (ec) throw predmap::Error("cannot move output into '" + o.out + "': " + ec.message());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || pcl::console::find_switch(argc, argv, "-h") ||
      pcl::console::find_switch(argc, argv, "--help")) {
    printHelp(argv[0]);
    return argc < 2 ? 2 : 0;
  }
  try {
    run(parse(argc, argv));
  } catch (const std::exception& e) {
    std::cerr << "predmap_sim: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
