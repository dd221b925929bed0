// predmap_openni_viewer: the live demo. Clouds from an OpenNI2 device, a directory of PCDs
// or an .oni recording (all through pcl::Grabber) go to the pipeline on its own thread;
// a PCLVisualizer shows the segmented height map, the tracked objects and their predicted
// positions, and with a goal (--goal, or a point picked in the window) the footstep plan of
// each cycle, made on a planner thread; with --headless, status lines and PNGs instead.
#include "cli.h"
#include "frame_mailbox.h"
#include "input_files.h"
#include "pcd_replay_grabber.h"
#include "plan_worker.h"
#include "viewer_options.h"

#include <predmap/common/error.h>
#include <predmap/io/grid_png.h>
#include <predmap/io/map_images.h>
#include <predmap/io/pcd_file.h>
#include <predmap/io/plan_image.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>

#include <pcl/io/oni_grabber.h>
#include <pcl/io/openni2_grabber.h>
#include <pcl/visualization/pcl_visualizer.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>

namespace fs = std::filesystem;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

namespace {

void printHelp(const char* argv0) {
  std::printf(
      "Usage: %s [source] [pose] [display]\n"
      "The live demo: clouds through the whole predmap cycle, shown as they come.\n"
      "Source (one):\n"
      "  (none)               a live OpenNI2 device (Asus Xtion, PrimeSense, Kinect v1)\n"
      "  --replay DIR         the PCDs of DIR in name order, read by predmap's checked loader:\n"
      "                       a bad file is skipped with a message and counted\n"
      "  --stop-on-bad-frame  (replay) stop at the first bad file instead, exit 2\n"
      "  --rate HZ            replay rate (default 15, at most 1000)\n"
      "  --loop               replay (or .oni) again and again\n"
      "  --oni FILE           an OpenNI recording (pcl::ONIGrabber)\n"
      "Camera pose (map frame: z up, floor at 0, robot at the origin looking along +x):\n"
      "  --height M --pitch DEG --roll DEG   a fixed head pose (defaults 1.65 m, 45 down, 0)\n"
      "  --level              estimate it from the dominant plane of the first frame\n"
      "  default              each cloud's VIEWPOINT if it has one, else --level\n"
      "%s"
      "%s"
      "%s"
      "  (window mode: shift+click a point of the map to plan to it, heading away from the\n"
      "  start; the plan is redrawn with each cycle's maps)\n"
      "Display:\n"
      "  --headless           no window: a status line per frame, PNGs every --png-every\n"
      "  --out DIR            where --headless writes PNGs (default viewer_out)\n"
      "  --png-every N        frames between PNGs (default 10)\n"
      "  --image-scale K      draw each cell of the PNGs as K x K pixels (1-16, default 1)\n"
      "  --screenshot FILE    (window mode) save a screenshot after the first frames and exit\n"
      "                       (window mode needs a display: DISPLAY set, or xvfb-run)\n"
      "  --frames N           stop after N processed frames\n"
      "  --timeout S          stop after S seconds\n"
      "Status: fps processed, cycle ms, latency (frame read to its maps published, ms),\n"
      "frames dropped because the pipeline was busy; at the end the largest latency. With a\n"
      "goal, a line per plan: 'plan for frame N: found, K footsteps, cost C, E expansions,\n"
      "T ms' (or none, with the reason), and plan_NNNN.png beside the other PNGs.\n"
      "Exit 0, or 2 on bad arguments or when no device is found (one line, names --replay).\n",
      argv0, predmap_apps::kPipelineHelp, predmap_apps::kMappingHelp, predmap_apps::kPlannerHelp);
}

using Options = predmap_apps::ViewerOptions;

std::shared_ptr<pcl::Grabber> makeGrabber(const Options& o) {
  if (o.source == Options::Source::Replay) {
    std::vector<std::string> files;
    for (const auto& f : predmap_apps::pcdFilesIn(o.path, "--replay")) files.push_back(f.string());
    return std::make_shared<predmap_apps::PcdReplayGrabber>(files, o.rate, o.loop,
                                                            o.stop_on_bad_frame);
  }
  if (o.source == Options::Source::Oni) {
    if (!predmap_apps::isRegularFile(o.path))
      throw predmap::Error("--oni '" + o.path + "' is not a file");
    return std::make_shared<pcl::ONIGrabber>(o.path, o.loop, true);
  }
  try {
    return std::make_shared<pcl::io::OpenNI2Grabber>();
  } catch (const std::exception& e) {
    throw predmap::Error(
        std::string("no OpenNI device found (") + e.what() +
        "); connect one, or replay a recording with --replay DIR (e.g. pcd/fig5) or --oni FILE");
  }
}

Eigen::Isometry3f fixedPose(const Options& o) {
  Eigen::Isometry3f pose = predmap::sim::DepthCamera::headPose(
      0.f, 0.f, o.height, 0.f, static_cast<float>(o.pitch_deg * M_PI / 180.0));
  pose.linear() = pose.linear() * Eigen::AngleAxisf(static_cast<float>(o.roll_deg * M_PI / 180.0),
                                                    Eigen::Vector3f::UnitZ())
                                      .toRotationMatrix();
  return pose;
}

// What the display shows of one cycle; written by the pipeline thread, read by the main one.
struct Shared {
  std::mutex mutex;
  predmap::PredictionMapSet::ConstPtr set;
  long processed = 0, errors = 0;
  double cycle_ms = 0.0, fps = 0.0;
  double latency_ms = 0.0, max_latency_ms = 0.0;  // frame posted -> its maps published
};

// The pipeline thread: takes the newest cloud, runs the cycle, publishes.
// The pipeline is built by run() (so that a bad --global-map is the program's error) and
// owned by this thread from then on.
void runPipeline(const Options& o, predmap::Pipeline& pipeline, predmap_apps::FrameMailbox& mailbox,
                 predmap_apps::PlanWorker* planner, Shared& shared, std::atomic<bool>& stop) {
  bool have_pose = false;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  const auto start = Clock::now();
  auto last = start;
  while (!stop) {
    Clock::time_point posted;
    const Cloud::ConstPtr cloud = mailbox.take(std::chrono::milliseconds(100), posted);
    if (!cloud) continue;
    try {
      if (o.fixed_pose) {
        pose = fixedPose(o);
      } else if (!o.level && predmap::hasViewpoint(*cloud)) {
        pose = predmap::viewpointPose(*cloud);
      } else if (!have_pose) {
        pose = predmap::estimateLevelPose(*cloud).pose;  // once: the floor does not move
        have_pose = true;
      }
      const auto now = Clock::now();
      const auto set = pipeline.update<pcl::PointXYZ>(
          cloud, pose, std::chrono::duration<double>(now - start).count());
      std::lock_guard<std::mutex> lock(shared.mutex);
      shared.set = set;
      ++shared.processed;
      if (planner) planner->post(set, shared.processed);
      shared.cycle_ms = pipeline.timings().total;
      shared.latency_ms = std::chrono::duration<double, std::milli>(Clock::now() - posted).count();
      shared.max_latency_ms = std::max(shared.max_latency_ms, shared.latency_ms);
      const double dt = std::chrono::duration<double>(now - last).count();
      if (shared.processed > 1 && dt > 0)
        shared.fps = shared.fps == 0 ? 1.0 / dt : 0.8 * shared.fps + 0.2 / dt;
      last = now;
    } catch (const std::exception& e) {
      std::cerr << "predmap_openni_viewer: frame skipped: " << e.what() << "\n";
      std::lock_guard<std::mutex> lock(shared.mutex);
      ++shared.errors;
    }
  }
  try {
    if (predmap_apps::saveGlobalMap(o.mapping, pipeline))
      std::cerr << "predmap_openni_viewer: global map (" << pipeline.integratedFrames()
                << " frames integrated) saved to " << o.mapping.save << "\n";
  } catch (const std::exception& e) {
    std::cerr << "predmap_openni_viewer: error: " << e.what() << "\n";
  }
}

// The map as coloured points at the cell centres (planar green, non-planar red, darker
// near edges), and each predicted object as spheres along its path, red now to blue at the
// horizon, their radius growing with the prediction's uncertainty (half the growth radius).
void draw(pcl::visualization::PCLVisualizer& viewer, const predmap::PredictionMapSet& set) {
  const predmap::GridGeometry& g = set.geometry();
  const predmap::RgbImage edges = predmap::renderEdges(set.baseClasses(), set.baseEdgeDistance(),
                                                       std::max(set.inflationRadius(), 1e-3f));
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  for (int r = 0; r < g.rows(); ++r)
    for (int c = 0; c < g.cols(); ++c) {
      const float h = set.baseHeights()(r, c);
      if (!std::isfinite(h)) continue;
      const predmap::Position p = g.cellCentre(predmap::Index(r, c));
      const std::uint8_t* rgb =
          edges.rgb.data() + 3 * (static_cast<std::size_t>(g.rows() - 1 - r) * edges.width + c);
      pcl::PointXYZRGB q;
      q.x = p.x(), q.y = p.y(), q.z = h;
      q.r = rgb[0], q.g = rgb[1], q.b = rgb[2];
      cloud->push_back(q);
    }
  if (!viewer.updatePointCloud(cloud, "map")) viewer.addPointCloud(cloud, "map");
  viewer.setPointCloudRenderingProperties(pcl::visualization::PCL_VISUALIZER_POINT_SIZE, 3, "map");
  viewer.removeAllShapes();
  const int last = std::max(1, set.mapCount() - 1);
  const auto& objects = set.objects();
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto& o = objects[i];
    // Shape ids per entry: a track's early-stop hypothesis shares its track id.
    const std::string entry = std::to_string(i);
    for (int k = 0; k < set.mapCount(); k += 2) {
      const auto& pl = set.placement(o, k);
      const double t = static_cast<double>(k) / last;
      pcl::PointXYZ c(pl.position.x(), pl.position.y(), o.top);
      viewer.addSphere(c, 0.04 + 0.5 * pl.growth, 1.0 - t, 0.3, t,
                       "obj" + entry + "_" + std::to_string(k));
    }
    if (i > 0 && objects[i - 1].track_id == o.track_id) continue;  // labelled once
    pcl::PointXYZ label(o.centroid.x(), o.centroid.y(), o.top + 0.15f);
    viewer.addText3D("#" + std::to_string(o.track_id), label, 0.08, 1, 1, 1, "id" + entry);
  }
}

using PlanResult = predmap_apps::PlanWorker::Result;

// The plan's soles as outlines 1 cm above their support, left magenta and right white (as
// in plan.png). draw() removes every shape, so the plan is drawn again after it.
void drawPlan(pcl::visualization::PCLVisualizer& viewer, const PlanResult& r,
              const predmap::RobotModel& robot) {
  int k = 0;
  for (const predmap::Footstep& f : r.plan.footsteps) {
    auto sole = std::make_shared<Cloud>();
    const float c = std::cos(f.yaw), s = std::sin(f.yaw);
    const float z = (std::isfinite(f.z) ? f.z : 0.f) + 0.01f;
    for (const auto& [u, v] : {std::pair{1.f, 1.f}, {1.f, -1.f}, {-1.f, -1.f}, {-1.f, 1.f}}) {
      const float dx = 0.5f * u * robot.foot_length, dy = 0.5f * v * robot.foot_width;
      sole->push_back(pcl::PointXYZ(f.x + c * dx - s * dy, f.y + s * dx + c * dy, z));
    }
    const bool left = f.foot == predmap::Foot::Left;
    const std::string id = "step" + std::to_string(k++);
    viewer.addPolygon<pcl::PointXYZ>(sole, 1.0, left ? 0.0 : 1.0, 1.0, id);
    viewer.setShapeRenderingProperties(pcl::visualization::PCL_VISUALIZER_LINE_WIDTH, 3, id);
  }
}

void writePngs(const Options& o, const predmap::PredictionMapSet& set, long frame,
               const PlanResult* plan) {
  fs::create_directories(o.out);
  const auto png = [&](const char* name, const predmap::RgbImage& image) {
    predmap::savePng((fs::path(o.out) / name).string(),
                     o.image_scale > 1 ? predmap::upscaled(image, o.image_scale) : image);
  };
  char name[64];
  std::snprintf(name, sizeof name, "predictions_%04ld.png", frame);
  png(name, predmap::renderPredictions(set));
  std::snprintf(name, sizeof name, "classes_%04ld.png", frame);
  png(name, predmap::renderClasses(set.baseClasses()));
  if (!plan || !plan->set) return;
  std::snprintf(name, sizeof name, "plan_%04ld.png", plan->frame);
  png(name, predmap::renderPlan(*plan->set, plan->plan, o.planning.params.robot));
}

std::string planLine(const PlanResult& r) {
  return "plan for frame " + std::to_string(r.frame) + ": " + predmap_apps::PlanWorker::describe(r);
}

// Stops the grabber and joins the pipeline thread however the display loop ends (an
// exception included: a joinable thread must not be destroyed).
struct Worker {
  Worker(pcl::Grabber& g, predmap_apps::FrameMailbox& m) : grabber(g), mailbox(m) {}
  pcl::Grabber& grabber;
  predmap_apps::FrameMailbox& mailbox;
  std::atomic<bool> stop{false};
  std::thread thread;
  ~Worker() {
    grabber.stop();
    stop = true;
    mailbox.close();
    if (thread.joinable()) thread.join();
  }
};

// Shows a new cycle: redraws the window, or prints the status line and writes PNGs.
// Returns true when the run is complete (the screenshot taken).
bool show(const Options& o, pcl::visualization::PCLVisualizer* viewer,
          const predmap::PredictionMapSet& set, const PlanResult* plan, long processed, double fps,
          double cycle, double latency, long dropped) {
  char status[200];
  std::snprintf(
      status, sizeof status,
      "frame %ld: %.1f fps, cycle %.2f ms, latency %.1f ms, dropped %ld, %zu known cells, %zu "
      "moving objects",
      processed, fps, cycle, latency, dropped, set.baseHeights().countKnown(),
      set.predictedTracks());
  if (!viewer) {
    std::printf("%s\n", status);
    std::fflush(stdout);
    if (processed % o.png_every == 1 || o.png_every == 1) writePngs(o, set, processed, plan);
    return false;
  }
  draw(*viewer, set);
  // draw() removed every shape, the status text and the plan too.
  if (plan) drawPlan(*viewer, *plan, o.planning.params.robot);
  if (!viewer->updateText(status, 10, 40, 14, 1, 1, 1, "status"))
    viewer->addText(status, 10, 40, 14, 1, 1, 1, "status");
  std::string line = plan ? planLine(*plan) : "shift+click the map to plan to a point";
  if (line.size() > 100) line = line.substr(0, 97) + "...";  // the window's width
  if (!viewer->updateText(line, 10, 20, 14, 1, 1, 1, "plan"))
    viewer->addText(line, 10, 20, 14, 1, 1, 1, "plan");
  if (o.screenshot.empty() || processed < 8) return false;
  viewer->spinOnce(100);
  viewer->saveScreenshot(o.screenshot);
  return true;
}

int run(const Options& o) {
  // VTK aborts the process when it cannot open a window: say so in one line instead.
  const char* display = std::getenv("DISPLAY");
  if (!o.headless && (!display || !*display))
    throw predmap::Error(
        "window mode needs a display and DISPLAY is not set: use --headless, or run under "
        "xvfb-run");
  predmap::Pipeline pipeline(o.config);
  predmap_apps::loadGlobalMap(o.mapping, pipeline);
  const std::shared_ptr<pcl::Grabber> grabber = makeGrabber(o);
  const auto* replay = dynamic_cast<const predmap_apps::PcdReplayGrabber*>(grabber.get());
  predmap_apps::FrameMailbox mailbox;
  std::function<void(const Cloud::ConstPtr&)> callback = [&mailbox](const Cloud::ConstPtr& c) {
    mailbox.post(c);
  };
  grabber->registerCallback(callback);
  Shared shared;
  // A window can be given a goal at any time; headless runs plan only to --goal.
  std::unique_ptr<predmap_apps::PlanWorker> planner;
  if (o.planning.goal_given || !o.headless)
    planner = std::make_unique<predmap_apps::PlanWorker>(o.planning);
  std::unique_ptr<pcl::visualization::PCLVisualizer> viewer;
  if (!o.headless) {
    viewer = std::make_unique<pcl::visualization::PCLVisualizer>("predmap");
    viewer->setBackgroundColor(0.05, 0.05, 0.1);
    viewer->setCameraPosition(-1.5, 0, 3.0, 2.5, 0, 0, 0, 0, 1);
    viewer->addText("waiting for frames", 10, 40, 14, 1, 1, 1, "status");
    viewer->registerPointPickingCallback([&](const pcl::visualization::PointPickingEvent& e) {
      float x, y, z;
      e.getPoint(x, y, z);
      if (e.getPointIndex() < 0 || !std::isfinite(x) || !std::isfinite(y)) return;
      const predmap::RobotPose& from = o.planning.start;
      planner->setGoal({x, y, std::atan2(y - from.y, x - from.x)});
    });
  }
  PlanResult plan;  // the newest plan shown
  long plans_seen = 0;
  {
    Worker worker(*grabber, mailbox);
    worker.thread = std::thread(runPipeline, std::cref(o), std::ref(pipeline), std::ref(mailbox),
                                planner.get(), std::ref(shared), std::ref(worker.stop));
    grabber->start();
    const auto start = Clock::now();
    long shown = 0;
    for (bool done = false; !done;) {
      if (viewer) {
        viewer->spinOnce(30);
        done = viewer->wasStopped();
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      predmap::PredictionMapSet::ConstPtr set;
      long processed, errors;
      double fps, cycle, latency;
      {
        std::lock_guard<std::mutex> lock(shared.mutex);
        set = shared.set, processed = shared.processed, errors = shared.errors, fps = shared.fps,
        cycle = shared.cycle_ms;
        latency = shared.latency_ms;
      }
      const bool new_plan = planner && planner->latest(plans_seen, plan);
      if (new_plan && !viewer) std::printf("%s\n", planLine(plan).c_str());
      if (set && (processed != shown || (new_plan && viewer))) {
        shown = processed;
        done = show(o, viewer.get(), *set, plans_seen ? &plan : nullptr, processed, fps, cycle,
                    latency, mailbox.dropped()) ||
               done;
      }
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      if (o.max_frames > 0 && processed >= o.max_frames) done = true;
      if (o.timeout > 0 && elapsed > o.timeout) done = true;
      // A replay ends when its grabber has gone through the files and every posted frame
      // was processed, dropped or skipped.
      if (replay && replay->finished() &&
          processed + errors + mailbox.dropped() >= mailbox.received())
        done = true;
      if (o.source == Options::Source::Oni && !o.loop && !grabber->isRunning() && elapsed > 1.0)
        done = true;
    }
  }  // the worker stops and joins here
  const long bad_files = replay ? replay->badFrames() : 0;
  if (o.headless) {
    // The last frame's plan: its maps were posted before the pipeline's thread ended.
    if (planner && planner->drain(std::chrono::seconds(60)) && planner->latest(plans_seen, plan))
      std::printf("%s\n", planLine(plan).c_str());
    if (shared.set) writePngs(o, *shared.set, shared.processed, plans_seen ? &plan : nullptr);
    std::printf(
        "done: %ld frames processed, %ld dropped, %ld skipped, %ld unreadable, max latency %.1f "
        "ms\n",
        shared.processed, mailbox.dropped(), shared.errors, bad_files, shared.max_latency_ms);
  }
  if (replay && !replay->failure().empty()) throw predmap::Error(replay->failure());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (predmap_apps::wantsHelp(argc, argv)) {
    printHelp(argv[0]);
    return 0;
  }
  return predmap_apps::runMain("predmap_openni_viewer",
                               [&] { return run(predmap_apps::parseViewerOptions(argc, argv)); });
}
