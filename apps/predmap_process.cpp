// predmap_process: the main job. Runs the whole cycle (projection, median, shadow filling,
// normals, segmentation, tracking, prediction maps) on a PCD file or a directory of PCDs
// taken as a sequence, and writes per frame the labelled grid, a JSON description and
// images like the paper's Figs. 4 and 5. PCL tools style: help, load, compute, save.
#include "process_options.h"

#include <predmap/common/error.h>
#include <predmap/io/frame_json.h>
#include <predmap/io/grid_pcd.h>
#include <predmap/io/map_images.h>
#include <predmap/io/pcd_file.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/pipeline/pipeline.h>

#include <cstdio>
#include <fstream>
#include <iostream>

namespace fs = std::filesystem;
using predmap_apps::Options;

namespace {

// The sensor pose of frame i by the option that chose it.
Eigen::Isometry3f framePose(const Options& o, std::size_t i, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                            const fs::path& file) {
  if (!o.poses.empty()) return o.poses[i].pose;
  if (o.has_pose) return o.pose;
  if (o.level) return predmap::estimateLevelPose(cloud).pose;
  const Eigen::Isometry3f pose = predmap::viewpointPose(cloud);
  if (!predmap::hasViewpoint(cloud))
    std::cerr << "warning: " << file.string()
              << " has an identity VIEWPOINT: heights are in the sensor frame; pass --pose or --level\n";
  return pose;
}

void writeFrame(const fs::path& dir, const predmap::Pipeline& p, const predmap::PredictionMapSet& set) {
  fs::create_directories(dir);
  predmap::saveLabelledGridPCD((dir / "grid.pcd").string(), p.heights(), p.segmentation().labels);
  std::ofstream json(dir / "segments.json");
  predmap::writeFrameJson(json, p.segmentation(), p.objects(), p.tracker(), set);
  json.close();
  if (!json) throw predmap::Error("cannot write '" + (dir / "segments.json").string() + "'");
  predmap::savePng((dir / "height.png").string(), predmap::renderHeights(p.heights()));
  predmap::savePng((dir / "classes.png").string(), predmap::renderClasses(p.segmentation().classes));
  predmap::savePng((dir / "edges.png").string(),
                   predmap::renderEdges(set.baseClasses(), set.baseEdgeDistance(),
                                        std::max(set.inflationRadius(), 1e-3f)));
  predmap::savePng((dir / "predictions.png").string(), predmap::renderPredictions(set));
}

void writeTimes(std::ostream& o, const predmap::StageTimes& t) {
  o << "\"projection\": " << t.projection << ", \"median\": " << t.median
    << ", \"shadow_filling\": " << t.shadow_filling << ", \"normals\": " << t.normals
    << ", \"segmentation\": " << t.segmentation << ", \"detection\": " << t.detection
    << ", \"tracking\": " << t.tracking << ", \"prediction\": " << t.prediction << ", \"total\": " << t.total;
}

int run(const Options& o) {
  predmap::Pipeline pipeline(o.config);
  if (!o.global_map.empty())
    pipeline.setGlobalMap(std::make_shared<predmap::GlobalMap>(predmap::GlobalMap::load(o.global_map)));
  fs::create_directories(o.out);
  std::ofstream summary(fs::path(o.out) / "summary.json");
  summary << "{\n  \"frames\": [";
  for (std::size_t i = 0; i < o.files.size(); ++i) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    predmap::loadPcd(o.files[i].string(), *cloud);
    const double stamp = o.poses.empty() ? static_cast<double>(i) / o.fps : o.poses[i].stamp;
    const auto set = pipeline.update<pcl::PointXYZ>(cloud, framePose(o, i, *cloud, o.files[i]), stamp);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04zu", i);
    writeFrame(fs::path(o.out) / name, pipeline, *set);
    const predmap::StageTimes& t = pipeline.timings();
    summary << (i ? ",\n" : "\n") << "    {\"frame\": " << i << ", \"file\": \"" << o.files[i].filename().string()
            << "\", \"stamp\": " << stamp << ", \"segments\": " << pipeline.segmentation().segments.size()
            << ", \"objects\": " << pipeline.objects().size() << ", \"dynamic\": " << set->objects().size()
            << ", \"ms\": {";
    writeTimes(summary, t);
    summary << "}}";
    std::cerr << "[" << i + 1 << "/" << o.files.size() << "] " << o.files[i].filename().string() << ": "
              << pipeline.heights().countKnown() << " known cells, " << pipeline.segmentation().segments.size()
              << " segments, " << pipeline.objects().size() << " objects (" << set->objects().size()
              << " dynamic), cycle " << t.total << " ms -> " << (fs::path(o.out) / name).string() << "\n";
  }
  summary << "\n  ]\n}\n";
  summary.close();
  if (!summary) throw predmap::Error("cannot write '" + (fs::path(o.out) / "summary.json").string() + "'");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    if (!predmap_apps::parseProcessOptions(argc, argv, o)) {
      predmap_apps::printProcessHelp(argv[0]);
      return 0;
    }
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "predmap_process: error: " << e.what() << "\n";
    return 2;
  }
}
