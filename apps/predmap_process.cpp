// predmap_process: the main job. Runs the whole cycle (projection, median, shadow filling,
// normals, segmentation, tracking, prediction maps) on a PCD file or a directory of PCDs
// taken as a sequence, and writes per frame the labelled grid, a JSON description and
// images like the paper's Figs. 4 and 5. PCL tools style: help, load, compute, save.
#include "cli.h"
#include "frame_checks.h"
#include "output_files.h"
#include "process_options.h"

#include <predmap/common/error.h>
#include <predmap/io/frame_json.h>
#include <predmap/io/grid_pcd.h>
#include <predmap/io/json.h>
#include <predmap/io/map_images.h>
#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>

#include <cstdio>
#include <iostream>
#include <sstream>
#include <utility>

namespace fs = std::filesystem;
using predmap_apps::Options;

namespace {

// The sensor pose of frame i by the option that chose it, else by its VIEWPOINT
// (ViewpointPoses). --level levels every frame on its floor but holds one pose while the
// camera stands still on it.
class FramePoses {
public:
  explicit FramePoses(const Options& o) : o_(o), viewpoints_("", "--pose or --level") {}

  Eigen::Isometry3f pose(std::size_t i, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                         const fs::path& file) {
    if (!o_.poses.empty()) return o_.poses[i].pose;
    if (o_.has_pose) return o_.pose;
    return o_.level ? viewpoints_.levelled(cloud, file) : viewpoints_.pose(cloud, file);
  }
  /// Whether the last pose was levelled on the frame's floor.
  bool levelled() const { return o_.poses.empty() && !o_.has_pose && viewpoints_.lastLevelled(); }
  /// Whether the last cloud was taken as in the map frame (no pose of its camera).
  bool inMapFrame() const {
    return o_.poses.empty() && !o_.has_pose && !o_.level && viewpoints_.lastInMapFrame();
  }

private:
  const Options& o_;
  predmap_apps::ViewpointPoses viewpoints_;
};

void writeFrame(const fs::path& dir, const predmap::Pipeline& p,
                const predmap::PredictionMapSet& set, const Options& o) {
  using predmap_apps::writeAtomically;
  fs::create_directories(dir);
  const auto file = [&](const char* name) { return (dir / name).string(); };
  writeAtomically(file("grid.pcd"), [&](const std::string& tmp) {
    predmap::saveLabelledGridPCD(tmp, p.heights(), p.segmentation().labels);
  });
  std::ostringstream json;
  predmap::writeFrameJson(json, p.segmentation(), p.objects(), p.tracker(), set);
  predmap_apps::writeTextAtomically(file("segments.json"), json.str());
  const auto png = [&](const char* name, const predmap::RgbImage& image) {
    writeAtomically(file(name), [&](const std::string& tmp) {
      predmap::savePng(tmp, o.image_scale > 1 ? predmap::upscaled(image, o.image_scale) : image);
    });
  };
  png("height.png", predmap::renderHeights(p.heights()));
  png("classes.png", predmap::renderClasses(p.segmentation().classes));
  png("edges.png", predmap::renderEdges(set.baseClasses(), set.baseEdgeDistance(),
                                        std::max(set.inflationRadius(), 1e-3f)));
  png("predictions.png", predmap::renderPredictions(set));
  std::vector<int> ids;  // each object's track id, so one object keeps its colour over frames
  for (const int t : p.tracker().objectTracks())
    ids.push_back(t >= 0 ? p.tracker().tracks()[static_cast<std::size_t>(t)].id : 0);
  png("objects.png", predmap::renderObjects(p.segmentation().classes, p.objects(), ids));
  if (o.save_maps)
    writeAtomically(file("maps.bin"), [&](const std::string& tmp) { set.save(tmp); });
}

void writeTimes(std::ostream& o, const predmap::StageTimes& t) {
  using predmap::JsonNumber;
  o << "\"projection\": " << JsonNumber{t.projection} << ", \"median\": " << JsonNumber{t.median}
    << ", \"shadow_filling\": " << JsonNumber{t.shadow_filling}
    << ", \"hole_filling\": " << JsonNumber{t.hole_filling}
    << ", \"normals\": " << JsonNumber{t.normals}
    << ", \"segmentation\": " << JsonNumber{t.segmentation}
    << ", \"detection\": " << JsonNumber{t.detection}
    << ", \"tracking\": " << JsonNumber{t.tracking}
    << ", \"prediction\": " << JsonNumber{t.prediction}
    << ", \"mapping\": " << JsonNumber{t.mapping} << ", \"total\": " << JsonNumber{t.total};
}

// summary.json: the processed frames with their stage times, the skipped ones with the
// reason, and whether the run completed. Written atomically at the end and when a run
// fails, so it is always valid JSON.
class Summary {
public:
  explicit Summary(fs::path path) : path_(std::move(path)) {}
  void addFrame(std::size_t i, const fs::path& file, double stamp, std::size_t known_cells,
                const predmap::Pipeline& p, const predmap::PredictionMapSet& set) {
    std::ostringstream s;
    s << "    {\"frame\": " << i << ", \"file\": " << predmap::jsonString(file.filename().string())
      << ", \"stamp\": " << predmap::JsonNumber{stamp} << ", \"known_cells\": " << known_cells
      << ", \"segments\": " << p.segmentation().segments.size()
      << ", \"objects\": " << p.objects().size() << ", \"dynamic\": " << set.predictedTracks()
      << ", \"ms\": {";
    writeTimes(s, p.timings());
    s << "}}";
    frames_.push_back(s.str());
  }
  void addSkipped(std::size_t i, const fs::path& file, const std::string& why) {
    skipped_.push_back("    {\"frame\": " + std::to_string(i) +
                       ", \"file\": " + predmap::jsonString(file.filename().string()) +
                       ", \"error\": " + predmap::jsonString(why) + "}");
  }
  /// The global map's part of the run: frames integrated, left out for pose jumps, voxels.
  void setMapping(const predmap::Pipeline& p, const std::string& saved) {
    std::ostringstream s;
    s << "{\"integrated_frames\": " << p.integratedFrames()
      << ", \"jumped_frames\": " << p.jumpedFrames()
      << ", \"nodes\": " << (p.globalMap() ? p.globalMap()->size() : 0)
      << ", \"saved\": " << (saved.empty() ? "null" : predmap::jsonString(saved)) << "}";
    mapping_ = s.str();
  }
  std::size_t processed() const { return frames_.size(); }
  std::size_t skipped() const { return skipped_.size(); }
  void write(const std::string& error) const {
    std::string s = "{\n  \"complete\": " + std::string(error.empty() ? "true" : "false");
    if (!error.empty()) s += ",\n  \"error\": " + predmap::jsonString(error);
    s += ",\n  \"global_map\": " + mapping_;
    s += ",\n  \"frames\": [" + join(frames_) + "],\n  \"skipped\": [" + join(skipped_) + "]\n}\n";
    predmap_apps::writeTextAtomically(path_.string(), s);
  }

private:
  static std::string join(const std::vector<std::string>& items) {
    std::string s;
    for (std::size_t k = 0; k < items.size(); ++k) s += (k ? ",\n" : "\n") + items[k];
    return items.empty() ? s : s + "\n  ";
  }
  fs::path path_;
  std::vector<std::string> frames_, skipped_;
  std::string mapping_ = "null";
};

// Loads frame i and runs one cycle; false (with the reason) for a frame that is bad input:
// an unreadable PCD, a cloud without finite points, a floor that cannot be found.
// missed: gridMissedWarning's warning for a frame that left the grid almost empty.
bool processFrame(const Options& o, std::size_t i, predmap::Pipeline& pipeline, FramePoses& poses,
                  predmap_apps::FirstFrameGrid& first_grid, double& stamp,
                  predmap::PredictionMapSet::ConstPtr& set, std::string& why, std::string& missed) {
  try {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    predmap::loadPcd(o.files[i].string(), *cloud);
    stamp = !o.poses.empty()    ? o.poses[i].stamp
            : !o.stamps.empty() ? o.stamps[i]
                                : static_cast<double>(i) / o.fps;
    const Eigen::Isometry3f pose = poses.pose(i, *cloud, o.files[i]);
    first_grid.place(pipeline, *cloud, pose, poses.levelled());
    // A cloud already in the map frame has no camera rays to smooth its depth along.
    pipeline.setDepthSmoothing(poses.inMapFrame() ? 0.f : o.config.depth_smoothing);
    set = pipeline.update<pcl::PointXYZ>(cloud, pose, stamp);
    missed =
        predmap_apps::gridMissedWarning(pipeline.rawHeights(), *cloud, "--poses, --pose, --level");
    return true;
  } catch (const predmap::Error& e) {
    why = e.what();
    return false;
  }
}

int run(const Options& o) {
  predmap::Pipeline pipeline(o.config);
  FramePoses poses(o);
  predmap_apps::FirstFrameGrid first_grid("", o.origin_given);
  predmap_apps::loadGlobalMap(o.mapping, pipeline);
  fs::create_directories(o.out);
  Summary summary(fs::path(o.out) / "summary.json");
  if (o.files.size() > 1 && !o.stamps.empty())
    std::cerr << "time stamps from the file names: " << o.files.size() << " frames over "
              << o.stamps.back() << " s\n";
  std::size_t missed_frames = 0;  // frames that left the grid almost empty
  try {
    for (std::size_t i = 0; i < o.files.size(); ++i) {
      double stamp = 0.0;
      predmap::PredictionMapSet::ConstPtr set;
      std::string why, missed;
      const std::string progress = "[" + std::to_string(i + 1) + "/" +
                                   std::to_string(o.files.size()) + "] " +
                                   o.files[i].filename().string() + ": ";
      if (!processFrame(o, i, pipeline, poses, first_grid, stamp, set, why, missed)) {
        // A single input file that is bad is the run's error, in one line.
        if (o.stop_on_bad_frame || o.files.size() == 1) throw predmap::Error(why);
        std::cerr << progress << "skipped: " << why << "\n";
        summary.addSkipped(i, o.files[i], why);
        continue;
      }
      if (!missed.empty() && missed_frames++ == 0)  // said once; counted at the end
        std::cerr << "warning: " << o.files[i].string() << ": " << missed << "\n";
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04zu", i);
      writeFrame(fs::path(o.out) / name, pipeline, *set, o);
      const std::size_t known = pipeline.heights().countKnown();
      summary.addFrame(i, o.files[i], stamp, known, pipeline, *set);
      std::cerr << progress << "t = " << stamp << " s, " << known << " known cells, "
                << pipeline.segmentation().segments.size() << " segments, "
                << pipeline.objects().size() << " objects (" << set->predictedTracks()
                << " dynamic), cycle " << pipeline.timings().total << " ms -> "
                << (fs::path(o.out) / name).string() << "\n";
    }
    if (summary.processed() == 0) throw predmap::Error("no frame could be processed (all skipped)");
    const bool saved = predmap_apps::saveGlobalMap(o.mapping, pipeline);
    summary.setMapping(pipeline, saved ? o.mapping.save : "");
  } catch (const std::exception& e) {
    summary.setMapping(pipeline, "");
    summary.write(e.what());  // what was processed stays described
    throw;
  }
  summary.write("");
  if (missed_frames > 1)
    std::cerr << "predmap_process: " << missed_frames << " of " << summary.processed()
              << " frames left the grid almost empty (see the first warning)\n";
  if (summary.skipped() > 0)
    std::cerr << "predmap_process: " << summary.skipped() << " of " << o.files.size()
              << " frames skipped\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return predmap_apps::runMain("predmap_process", [&] {
    Options o;
    if (!predmap_apps::parseProcessOptions(argc, argv, o)) {
      predmap_apps::printProcessHelp(argv[0]);
      return 0;
    }
    return run(o);
  });
}
