#pragma once
// predmap_openni_viewer's command line.
#include "mapping_options.h"
#include "pipeline_options.h"
#include "planner_options.h"

#include <predmap/pipeline/pipeline_config.h>

#include <string>

namespace predmap_apps {

struct ViewerOptions {
  static PlannerOptions greedy() {
    PlannerOptions p;
    p.params.initial_weight = p.params.heuristic_weight = 6.f;
    return p;
  }

  enum class Source { Device, Replay, Oni } source = Source::Device;
  std::string path, out = "viewer_out", screenshot;
  float rate = 15.f;
  bool loop = false, headless = false, level = false, fixed_pose = false;
  bool stop_on_bad_frame = false;
  float height = 1.65f, pitch_deg = 45.f, roll_deg = 0.f;
  int png_every = 10;
  int image_scale = 1;  // --image-scale: pixels per cell along each side of the PNGs
  long max_frames = 0;
  double timeout = 0.0;
  MappingOptions mapping;
  /// Plans on each cycle's maps from the robot's feet (--start) to --goal (or a goal
  /// picked in the window); a given --start and --goal lie inside the grid.
  /// One greedy pass (w = 6) by default, so that plans keep up with the cycles
  /// (predmap_plan improves its single plan while the budget lasts).
  PlannerOptions planning = greedy();
  /// The pipeline, from predmap_process's grid and threshold options (config.mapping from
  /// the mapping options); validated.
  predmap::PipelineConfig config;
};

/// Parses argv (help is handled before). Throws predmap::Error naming the option.
ViewerOptions parseViewerOptions(int argc, char** argv);

}  // namespace predmap_apps
