// predmap_sim: render a named scenario with the virtual depth camera into a PCD sequence
// with camera poses and ground truth, for demos and tests without a camera.
#include <predmap/common/error.h>
#include <predmap/io/json.h>
#include <predmap/io/pcd_file.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include "cli.h"
#include "sim_options.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;
using namespace predmap;

namespace {

void printHelp(const char* argv0) {
  std::printf(
      "Usage: %s --scenario NAME --frames N --out DIR [options]\n"
      "  --scenario NAME   fig5 | gap | oncoming | crossing | walk | random (docs/scenarios.md)\n"
      "  --frames N        number of frames (> 0)\n"
      "  --out DIR         output directory; must not exist or be empty\n"
      "Options:\n"
      "  --fps F           frame rate (default 30)\n"
      "  --noise SIGMA     structured-light depth noise: sigma = SIGMA * z^2 metres (default 0)\n"
      "  --dropout P       probability that a valid pixel drops out (default 0)\n"
      "  --seed S          random seed for noise and for the random scenario (default 1)\n"
      "  --quantize Q      round depth to multiples of Q metres, as a sensor does (default 0)\n"
      "  --qvga            render 320x240 (the Xtion's QVGA mode) instead of 640x480\n"
      "  --survey          a survey for building a global map before the run: the static\n"
      "                    objects only, the camera walking once around the grid's centre\n"
      "                    over the frames (its height, pitch and distance kept), e.g.\n"
      "                    --frames 72, then predmap_process DIR --poses DIR/poses.txt\n"
      "                    --map-every 1 --save-global-map FILE\n"
      "  -h, --help        this text\n"
      "Writes into DIR:\n"
      "  cloud_NNNN.pcd    organized 640x480 (or 320x240) PointXYZ in the camera optical frame\n"
      "                    (binary_compressed; the camera pose is the PCD VIEWPOINT)\n"
      "  poses.txt         one line per frame: stamp x y z qx qy qz qw (camera in map frame)\n"
      "  ground_truth/labels_NNNN.pcd  ground-truth grid (organized PointXYZL over the scenario's "
      "grid:\n"
      "                    cell centre, true height, label 0 = floor, i = object i)\n"
      "  ground_truth.json scenario, objects, per-frame poses and object states, and each\n"
      "                    object's true trajectory to 10 s past the last frame\n"
      "Errors (unknown scenario, frames <= 0, negative noise, unwritable DIR) print one line\n"
      "and exit with code 2; output is written to DIR.partial and moved into place only when\n"
      "complete.\n",
      argv0);
}

using Options = predmap_apps::SimOptions;

std::string vec(std::initializer_list<float> v) {
  std::ostringstream s;
  writeJsonArray(s, std::vector<float>(v), static_cast<int>(v.size()));
  return s.str();
}

const char* shapeName(sim::Primitive::Shape s) {
  switch (s) {
    case sim::Primitive::Shape::Box: return "box";
    case sim::Primitive::Shape::Sphere: return "sphere";
    case sim::Primitive::Shape::Cylinder: return "cylinder";
    case sim::Primitive::Shape::Ramp: return "ramp";
  }
  return "?";
}

const char* motionName(sim::Motion::Type t) {
  switch (t) {
    case sim::Motion::Type::Static: return "static";
    case sim::Motion::Type::Sliding: return "sliding";
    case sim::Motion::Type::Rolling: return "rolling";
  }
  return "?";
}

// The object's outline on the floor: a polygon for boxes and ramps, a circle otherwise.
std::string footprint(const sim::Primitive& p, const Eigen::Vector3f& at) {
  if (p.shape == sim::Primitive::Shape::Sphere || p.shape == sim::Primitive::Shape::Cylinder)
    return "{\"circle\": " + vec({at.x(), at.y(), p.size.x()}) + "}";
  const float c = std::cos(p.yaw), s = std::sin(p.yaw);
  std::string out = "{\"polygon\": [";
  for (int i = 0; i < 4; ++i) {
    const float lx = ((i == 0 || i == 3) ? -0.5f : 0.5f) * p.size.x();
    const float ly = (i < 2 ? -0.5f : 0.5f) * p.size.y();
    out += (i ? ", " : "") + vec({at.x() + c * lx - s * ly, at.y() + s * lx + c * ly});
  }
  return out + "]}";
}

void writeLabels(const std::string& path, const sim::TopView& v) {
  const GridGeometry& g = v.heights.geometry();
  pcl::PointCloud<pcl::PointXYZL> cloud(static_cast<std::uint32_t>(g.cols()),
                                        static_cast<std::uint32_t>(g.rows()));
  cloud.is_dense = false;
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      pcl::PointXYZL& p = cloud.at(c, r);
      const Position xy = g.cellCentre(Index(r, c));
      p.x = xy.x();
      p.y = xy.y();
      p.z = v.heights(r, c);
      p.label = v.labels(r, c);
    }
  savePcd(path, cloud);
}

// The JSON head: scenario, grid and objects.
void writeHeader(std::ostream& j, const sim::Scenario& sc, const Options& o) {
  const GridGeometry& g = sc.grid;
  j << "{\n  \"scenario\": " << jsonString(sc.name)
    << ",\n  \"description\": " << jsonString(sc.description) << ",\n  \"seed\": " << o.seed
    << ",\n  \"fps\": " << JsonNumber{o.fps} << ",\n  \"frames\": " << o.frames
    << ",\n  \"noise\": " << JsonNumber{o.noise}
    << ",\n  \"survey\": " << (o.survey ? "true" : "false")
    << ",\n  \"grid\": {\"origin\": " << vec({g.origin().x(), g.origin().y()})
    << ", \"resolution\": " << JsonNumber{g.resolution()} << ", \"rows\": " << g.rows()
    << ", \"cols\": " << g.cols() << "},\n  \"start\": " << vec({sc.start.x(), sc.start.y()})
    << ",\n  \"goal\": " << vec({sc.goal.x(), sc.goal.y()}) << ",\n  \"objects\": [";
  for (std::size_t i = 0; i < sc.scene.objects.size(); ++i) {
    const sim::Primitive& p = sc.scene.objects[i];
    j << (i ? "," : "") << "\n    {\"id\": " << i + 1 << ", \"shape\": \"" << shapeName(p.shape)
      << "\", \"size\": " << vec({p.size.x(), p.size.y(), p.size.z()})
      << ", \"yaw\": " << JsonNumber{p.yaw}
      << ", \"planar_top\": " << (p.planarTop() ? "true" : "false") << ", \"motion\": \""
      << motionName(p.motion.type) << "\", \"friction\": " << JsonNumber{p.motion.friction} << "}";
  }
  j << "\n  ],\n";
}

void run(const Options& o) {
  sim::Scenario sc = sim::scenarioByName(o.scenario, o.seed);
  // A survey sees the static objects only (ids, ground truth and all), nothing moves.
  if (o.survey) sc.scene = sim::surveyScene(sc);
  const fs::path out(o.out);
  std::error_code exists_ec, empty_ec;
  if (fs::exists(out, exists_ec) &&
      !(fs::is_directory(out, exists_ec) && fs::is_empty(out, empty_ec) && !empty_ec))
    throw Error("--out '" + o.out + "' exists and is not an empty directory");
  const fs::path tmp = out.string() + ".partial";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  // Labels go to a subfolder, so DIR itself holds only the cloud sequence.
  if (!fs::create_directories(tmp / "ground_truth", ec) || ec)
    throw Error("cannot create '" + tmp.string() + "': " + ec.message());
  try {
    const sim::Simulation simulation(sc.scene);
    sim::DepthCamera camera(o.qvga ? sim::CameraIntrinsics::qvga() : sim::CameraIntrinsics());
    std::ofstream poses(tmp / "poses.txt");
    std::ofstream json(tmp / "ground_truth.json");
    writeHeader(json, sc, o);
    json << "  \"frames_data\": [";
    pcl::PointCloud<pcl::PointXYZ> cloud;
    for (int f = 0; f < o.frames; ++f) {
      const double stamp = f / static_cast<double>(o.fps);
      const Eigen::Isometry3f pose =  // the walk's camera moves; a survey's circles the grid
          o.survey ? sim::surveyPoseAt(sc, f / static_cast<double>(o.frames))
                   : sc.cameraPoseAt(stamp);
      const Eigen::Quaternionf q(pose.linear());
      const Eigen::Vector3f t = pose.translation();
      const sim::Scene scene = simulation.sceneAt(stamp);
      sim::DepthNoise noise;
      noise.sigma_quadratic = o.noise;
      noise.dropout = o.dropout;
      noise.quantization = o.quantize;
      noise.seed = o.seed * 7919u + static_cast<std::uint32_t>(f);
      camera.setNoise(noise);
      camera.render(scene, pose, cloud);
      char name[64];
      std::snprintf(name, sizeof name, "cloud_%04d.pcd", f);
      savePcd((tmp / name).string(), cloud);
      std::snprintf(name, sizeof name, "ground_truth/labels_%04d.pcd", f);
      writeLabels((tmp / name).string(), sim::renderTopView(scene, sc.grid));
      poses << stamp << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y()
            << ' ' << q.z() << ' ' << q.w() << '\n';
      json << (f ? "," : "") << "\n    {\"index\": " << f << ", \"stamp\": " << JsonNumber{stamp}
           << ", \"camera\": " << vec({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()})
           << ", \"labels\": \"" << name << "\", \"objects\": [";
      for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const sim::Primitive& p = scene.objects[i];
        json << (i ? ", " : "") << "{\"id\": " << i + 1
             << ", \"position\": " << vec({p.position.x(), p.position.y(), p.position.z()})
             << ", \"velocity\": " << vec({p.motion.velocity.x(), p.motion.velocity.y()})
             << ", \"footprint\": " << footprint(p, p.position) << "}";
      }
      json << "]}";
    }
    // True trajectories, 20 Hz, from t = 0 to 10 s past the last frame.
    const double end = (o.frames - 1) / static_cast<double>(o.fps) + 10.0;
    json << "\n  ],\n  \"trajectories\": [";
    for (std::size_t i = 0; i < sc.scene.objects.size(); ++i) {
      json << (i ? "," : "") << "\n    {\"id\": " << i + 1 << ", \"dt\": 0.05, \"samples\": [";
      const auto traj = simulation.trajectory(i, 0.0, end, 0.05);
      for (std::size_t k = 0; k < traj.size(); ++k) {
        const auto& s = traj[k];
        json << (k ? ", " : "")
             << vec({static_cast<float>(s.stamp), s.position.x(), s.position.y(), s.position.z(),
                     s.velocity.x(), s.velocity.y()});
      }
      json << "]}";
    }
    json << "\n  ]\n}\n";
    poses.close();
    json.close();
    if (!poses || !json)
      throw Error("cannot write poses.txt or ground_truth.json in '" + tmp.string() + "'");
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  fs::remove(out, ec);  // an empty directory, if any
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove_all(tmp, ec);
    throw Error("cannot move output into '" + o.out + "'");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || predmap_apps::wantsHelp(argc, argv)) {
    printHelp(argv[0]);
    return argc < 2 ? 2 : 0;
  }
  return predmap_apps::runMain("predmap_sim", [&] {
    run(predmap_apps::parseSimOptions(argc, argv));
    return 0;
  });
}
