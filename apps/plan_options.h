#pragma once
// predmap_plan's command line.
#include "mapping_options.h"
#include "pipeline_options.h"
#include "planner_options.h"

#include <predmap/pipeline/pipeline_config.h>

#include <cstdint>
#include <string>

namespace predmap_apps {

struct PlanOptions {
  std::string scenario, pcd, maps, out, poses_file;  // maps: --maps FILE
  std::uint32_t seed = 1;
  double observe = 1.0, fps = 30.0;
  bool fps_given = false;          // --fps wins over the stamps in the PCD files' names
  bool stop_on_bad_frame = false;  // --pcd: else a bad file is skipped and counted
  bool origin_given = false;       // --pcd --origin: else a levelled first frame places the grid
  PlannerOptions planning;         // start, goal, mode and budget
  MappingOptions mapping;          // --pcd: the global map's file options
  /// --pcd: the pipeline, from predmap_process's grid and threshold options (config.mapping
  /// from the mapping options); validated.
  predmap::PipelineConfig config;
};

/// Parses argv (help is handled before). Throws predmap::Error naming the option.
PlanOptions parsePlanOptions(int argc, char** argv);

}  // namespace predmap_apps
