// predmap_plan: plans a footstep path over the prediction maps of a simulated scenario or
// of a PCD sequence, prints it, and writes a JSON of the footsteps and a PNG of the plan
// over the predicted footprints (like the paper's Figs. 11 and 12).
#include "cli.h"
#include "frame_checks.h"
#include "input_files.h"
#include "output_files.h"
#include "plan_options.h"
#include "process_options.h"

#include <predmap/common/error.h>
#include <predmap/io/json.h>
#include <predmap/io/pcd_file.h>
#include <predmap/io/plan_image.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/planning/footstep_planner.h>
#include <predmap/sim/execution.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;
using namespace predmap;

namespace {

void printHelp(const char* argv0) {
  std::printf(
      "Usage: %s (--scenario NAME [--seed S] | --pcd DIR [--fps F] | --maps FILE) --out DIR "
      "[options]\n"
      "Observes a scene with the pipeline, plans a footstep path over the last cycle's\n"
      "prediction maps, prints it, and writes DIR/plan.json and DIR/plan.png.\n\n"
      "  --scenario NAME    a simulator scenario (fig5, gap, oncoming, crossing, walk, random),\n"
      "                     seen as true top views of its first grid at 30 fps; the plan is\n"
      "                     also played against the simulator's truth and any collision\n"
      "                     reported\n"
      "  --seed S           the random scenario's seed (default 1)\n"
      "  --observe T        seconds of observation before planning (default 1)\n"
      "  --pcd DIR          a directory of PCDs (pose from each VIEWPOINT; a camera's own\n"
      "                     cloud without one, as PCL's OpenNI grabber or pcl_io write it,\n"
      "                     levelled on the floor), at\n"
      "                     --fps (default: the stamps in the file names, as PCL's grabber\n"
      "                     writes them, else 30);\n"
      "  --poses FILE       with --pcd: stamps and poses, 'stamp x y z qx qy qz qw' per file (as\n"
      "                     predmap_sim writes poses.txt); overrides --fps and the VIEWPOINTs\n"
      "                     an unreadable file is skipped with a message and counted\n"
      "  --stop-on-bad-frame  stop at the first unreadable file instead (exit 2)\n"
      "  --maps FILE        prediction maps saved by predmap_process --save-maps\n"
      "                     (frame_NNNN/maps.bin): plans on them as they are, from the\n"
      "                     robot's feet at --start (taken as given, as with --pcd)\n"
      "  --global-map FILE, --save-global-map FILE, --no-online-map, --map-every N\n"
      "                     with --pcd: the global map, as in predmap_process\n"
      "  --rows, --cols, --resolution, --origin, --band, --no-median, --seed-angle, ...\n"
      "                     with --pcd: the grid and every threshold option of predmap_process\n"
      "                     (its --help lists them; the map count stays 20)\n"
      "  --start x y yaw    robot start: the feet's midpoint and heading (default 0.65 0 0); with\n"
      "                     --pcd the robot's own feet, taken as given (a head camera does not\n"
      "                     see them), with a scenario checked as footholds\n"
      "  --goal x y yaw     goal (default 3.65 0 0)\n"
      "  --static           ignore prediction: check every step in the current map\n"
      "  --expansions N     the search's budget, the same on every machine (default 60000)\n"
      "  --budget MS        also a planning time limit (default none)\n"
      "  -h, --help         this text\n"
      "plan.json: status, reason, cost, expansions, planning_ms and the footsteps (foot, x, y,\n"
      "z, yaw, time); when no plan is found, partial: the steps to the state the search\n"
      "reached nearest the goal (where no predicted object comes), partial_gain steps nearer\n"
      "than the start. plan.png: the footsteps (left magenta, right white) over the predicted\n"
      "footprints (red now to blue at the 10 s horizon). Exit 0 when a plan is found, 1 when\n"
      "none is (with the reason), 2 on bad arguments or input.\n",
      argv0);
}

using Options = predmap_apps::PlanOptions;

PredictionMapSet::ConstPtr observeScenario(const sim::Scenario& sc, double seconds) {
  PipelineConfig c;
  c.grid = sc.grid;
  Pipeline pipeline(c);
  const sim::Simulation sim(sc.scene);
  PredictionMapSet::ConstPtr set;
  for (int f = 0; f / 30.0 <= seconds + 1e-9; ++f)
    set = pipeline.update(sim::renderTopView(sim.sceneAt(f / 30.0), sc.grid).heights, f / 30.0);
  return set;
}

// Runs the pipeline over the PCDs of dir; a bad file is skipped with a message (a
// directory without one good file is an error).
PredictionMapSet::ConstPtr observePcds(const Options& o) {
  const std::string& dir = o.pcd;
  const std::vector<fs::path> files = predmap_apps::pcdFilesIn(dir, "--pcd");
  std::vector<predmap_apps::StampedPose> poses;
  if (!o.poses_file.empty()) {
    poses = predmap_apps::readPosesFile(o.poses_file);
    if (poses.size() != files.size())
      throw Error("poses file '" + o.poses_file + "' has " + std::to_string(poses.size()) +
                  " poses for " + std::to_string(files.size()) + " PCD files in '" + dir + "'");
  }
  Pipeline pipeline(o.config);
  predmap_apps::loadGlobalMap(o.mapping, pipeline);
  const double fps = o.fps;
  const std::vector<double> named =
      o.fps_given ? std::vector<double>() : predmap_apps::stampsFromFileNames(files);
  const bool stop_on_bad_frame = o.stop_on_bad_frame;
  PredictionMapSet::ConstPtr set;
  std::size_t skipped = 0;
  predmap_apps::ViewpointPoses viewpoints("predmap_plan: ", "--poses");
  predmap_apps::FirstFrameGrid first_grid("predmap_plan: ", o.origin_given);
  bool warned_missed = false;  // once per run
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      loadPcd(files[i].string(), *cloud);
      if (poses.empty()) {
        const Eigen::Isometry3f pose = viewpoints.pose(*cloud, files[i]);
        first_grid.place(pipeline, *cloud, pose, viewpoints.lastLevelled());
        // A cloud already in the map frame has no camera rays to smooth its depth along.
        pipeline.setDepthSmoothing(viewpoints.lastInMapFrame() ? 0.f : o.config.depth_smoothing);
        set = pipeline.update<pcl::PointXYZ>(cloud, pose, named.empty() ? i / fps : named[i]);
      } else
        set = pipeline.update<pcl::PointXYZ>(cloud, poses[i].pose, poses[i].stamp);
      const std::string missed =
          predmap_apps::gridMissedWarning(pipeline.rawHeights(), *cloud, "--poses");
      if (!missed.empty() && !std::exchange(warned_missed, true))
        std::cerr << "predmap_plan: warning: " << files[i].string() << ": " << missed << "\n";
    } catch (const Error& e) {
      if (stop_on_bad_frame) throw;
      std::cerr << "predmap_plan: frame skipped: " << e.what() << "\n";
      ++skipped;
    }
  }
  if (!set)
    throw Error("no frame of '" + dir + "' could be processed (" + std::to_string(skipped) +
                " skipped)");
  if (skipped)
    std::cerr << "predmap_plan: " << skipped << " of " << files.size() << " frames skipped\n";
  predmap_apps::saveGlobalMap(o.mapping, pipeline);
  return set;
}

// The feet either side of the --start pose, their heights from the map's support. The
// start must lie in the maps' grid, which with --follow is known only now (it moved with
// the camera): outside it, the error says where the grid is.
Plan planFromStartFeet(FootstepPlanner& planner, const PredictionMapSet::ConstPtr& set,
                       const Options& o) {
  predmap_apps::checkInGrid(
      "--start", o.planning.start, set->baseHeights().geometry(), "the maps' grid",
      o.config.follow.enabled ? ", which moved with the camera (--follow); give --start where the "
                                "robot's feet are in it"
                              : "; give --start where the robot's feet are in it");
  const auto [left, right] =
      FootstepPlanner::feetAt(o.planning.start, o.planning.params.robot.stance_width, NAN);
  return planner.planFromFeet(set, left, right, o.planning.goal, set->stamp());
}

const char* statusName(Plan::Status s) {
  switch (s) {
    case Plan::Status::Found: return "found";
    case Plan::Status::StartNotFoothold: return "start_not_foothold";
    case Plan::Status::GoalNotFoothold: return "goal_not_foothold";
    case Plan::Status::Unreachable: return "unreachable";
    default: return "budget_exhausted";
  }
}

void writeJson(const fs::path& path, const Plan& plan, const sim::ExecutionResult* exec) {
  using predmap::JsonNumber;
  std::ostringstream o;
  o << "{\n  \"status\": \"" << statusName(plan.status)
    << "\", \"reason\": " << predmap::jsonString(plan.reason)
    << ",\n  \"cost\": " << JsonNumber{plan.cost} << ", \"expansions\": " << plan.expansions
    << ", \"planning_ms\": " << JsonNumber{plan.planning_ms};
  if (exec)
    o << ",\n  \"execution\": {\"collided\": " << (exec->collided ? "true" : "false")
      << ", \"what\": " << predmap::jsonString(exec->what)
      << ", \"time\": " << JsonNumber{exec->time} << "}";
  const auto steps = [&](const char* name, const std::vector<Footstep>& footsteps) {
    o << ",\n  \"" << name << "\": [";
    for (std::size_t k = 0; k < footsteps.size(); ++k) {
      const Footstep& f = footsteps[k];
      o << (k ? ",\n" : "\n") << "    {\"foot\": \"" << (f.foot == Foot::Left ? "left" : "right")
        << "\", \"x\": " << JsonNumber{f.x} << ", \"y\": " << JsonNumber{f.y}
        << ", \"z\": " << JsonNumber{f.z} << ", \"yaw\": " << JsonNumber{f.yaw}
        << ", \"time\": " << JsonNumber{f.time} << "}";
    }
    o << "\n  ]";
  };
  steps("footsteps", plan.footsteps);
  // A failed search's way to the nearest state it reached (Plan::partial), for a closed
  // loop of the user's own that walks on.
  if (!plan.partial.empty()) {
    o << ",\n  \"partial_gain\": " << JsonNumber{plan.partial_gain};
    steps("partial", plan.partial);
  }
  o << "\n}\n";
  predmap_apps::writeTextAtomically(path.string(), o.str());
}

}  // namespace

int main(int argc, char** argv) {
  if (predmap_apps::wantsHelp(argc, argv)) {
    printHelp(argv[0]);
    return 0;
  }
  return predmap_apps::runMain("predmap_plan", [&] {
    const Options o = predmap_apps::parsePlanOptions(argc, argv);
    sim::Scenario sc;
    PredictionMapSet::ConstPtr set;
    if (!o.scenario.empty()) {
      sc = sim::scenarioByName(o.scenario, o.seed);
      set = observeScenario(sc, o.observe);
    } else if (!o.maps.empty()) {
      set = PredictionMapSet::load(o.maps);
    } else {
      set = observePcds(o);
    }
    FootstepPlanner planner(o.planning.params);
    // From a recording the start is the robot's own feet, which its head camera does not
    // see: taken as given. A scenario's top view sees them: checked as footholds.
    const Plan plan = o.scenario.empty() ? planFromStartFeet(planner, set, o)
                                         : planner.plan(set, o.planning.start, o.planning.goal);
    sim::ExecutionResult exec;
    if (plan.found() && !o.scenario.empty())
      exec = sim::executePlan(sc.scene, plan.footsteps, o.planning.params.robot);
    fs::create_directories(o.out);
    writeJson(fs::path(o.out) / "plan.json", plan,
              o.scenario.empty() || !plan.found() ? nullptr : &exec);
    const RgbImage image = renderPlan(*set, plan, o.planning.params.robot);
    predmap_apps::writeAtomically((fs::path(o.out) / "plan.png").string(),
                                  [&](const std::string& tmp) { savePng(tmp, image); });
    std::printf("%s: %s, %zu footsteps, cost %.2f, %ld expansions, %.1f ms\n",
                o.planning.params.mode == FootstepPlanner::Mode::Static ? "static" : "prediction",
                plan.found() ? "found" : plan.reason.c_str(), plan.footsteps.size(), plan.cost,
                plan.expansions, plan.planning_ms);
    for (const Footstep& f : plan.footsteps)
      std::printf("  %-5s x %6.3f y %6.3f z %5.3f yaw %6.3f t %5.2f\n",
                  f.foot == Foot::Left ? "left" : "right", f.x, f.y, f.z, f.yaw, f.time);
    if (plan.found() && !o.scenario.empty())
      std::printf("execution against the simulator: %s\n",
                  exec.collided ? ("collision: " + exec.what).c_str() : "no collision");
    std::printf("wrote %s/plan.json and %s/plan.png\n", o.out.c_str(), o.out.c_str());
    return plan.found() ? 0 : 1;
  });
}
