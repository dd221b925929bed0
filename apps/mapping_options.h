#pragma once
// The global-map options that predmap_process, predmap_plan and the viewer share: seed the
// online map from a file, save it at the end, turn online mapping off or change its rate.
#include "cli.h"

#include <predmap/pipeline/pipeline.h>

#include <string>

namespace predmap_apps {

struct MappingOptions {
  std::string load;               // --global-map FILE
  std::string save;               // --save-global-map FILE
  bool resolution_given = false;  // --map-resolution: else the default fitted to the grid
};

/// The options' lines for --help.
extern const char* const kMappingHelp;

/// Consumes option a (and its value) if it is one of the mapping options; false if not.
/// Throws predmap::Error naming the option for a bad value (a save path that is not .bt or
/// .ot, a rate out of range).
bool parseMappingOption(const std::string& a, ArgReader& args, MappingOptions& m,
                        predmap::GlobalMapping& config);

/// Loads --global-map into the pipeline (an error names the file, or the voxel size that
/// does not fit the grid); nothing without one.
void loadGlobalMap(const MappingOptions& m, predmap::Pipeline& pipeline);

/// Writes the pipeline's map to --save-global-map under a temporary name and renames it;
/// false (with a note on stderr) if there is no map to save, e.g. online mapping was off.
bool saveGlobalMap(const MappingOptions& m, const predmap::Pipeline& pipeline);

}  // namespace predmap_apps
