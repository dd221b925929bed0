#pragma once
// The grid, segmentation, object and prediction options that predmap_process and
// predmap_plan --pcd share: one parser, one help text, one validation.
#include "cli.h"
#include "mapping_options.h"

#include <predmap/pipeline/pipeline_config.h>

#include <Eigen/Core>

#include <string>

namespace predmap_apps {

/// The grid's size and place as parsed; the geometry is checked as a whole at the end.
struct GridOptions {
  int rows = 200, cols = 200;
  double resolution = 0.02;
  Eigen::Vector2f origin{0.5f, -2.f};  // y: without --origin, centred (finishPipelineOptions)
  bool origin_given = false;           // --origin: else a levelled recording may bring it nearer
};

/// The options' lines for --help ("Grid:", "Segmentation:", "Objects and tracking:",
/// "Prediction maps:"; the number of maps is each program's own option).
extern const char* const kPipelineHelp;

/// Consumes option a (and its values) if it is one of the pipeline options, into grid and
/// config; false if not. Throws predmap::Error naming the option for a bad value.
bool parsePipelineOption(const std::string& a, ArgReader& args, GridOptions& grid,
                         predmap::PipelineConfig& config);

/// Sets config.grid from grid, fits the global map's default voxel size (0.05 m) into what
/// the grid's cells allow (a quarter of a cell to 10 cells) unless --map-resolution was
/// given, and validates every stage's parameters now, before any output: throws
/// predmap::Error naming the option or parameter.
void finishPipelineOptions(const GridOptions& grid, const MappingOptions& mapping,
                           predmap::PipelineConfig& config);

}  // namespace predmap_apps
