#include "mapping_options.h"

#include "output_files.h"

#include <predmap/common/error.h>

#include <cstdio>

namespace predmap_apps {

const char* const kMappingHelp =
    "Global map (the static scene, OctoMap; online mapping is on by default):\n"
    "  --global-map FILE      seed the map from an OctoMap file (.bt / .ot)\n"
    "  --save-global-map FILE write the map at the end (.bt / .ot; OctoMap tools read it)\n"
    "  --no-online-map        do not integrate the frames (the map, if given, stays as it is)\n"
    "  --map-every N          integrate every N-th frame (default 2)\n"
    "  --map-resolution R     voxel size of a map built here, m (default 0.05, or the\n"
    "                         nearest the grid allows: a quarter of a cell to 10 cells;\n"
    "                         a seeded map keeps its own)\n";

namespace {
bool hasMapExtension(const std::string& path) {
  const auto ends = [&](const char* e) {
    return path.size() > 3 && path.compare(path.size() - 3, 3, e) == 0;
  };
  return ends(".bt") || ends(".ot");
}
}  // namespace

bool parseMappingOption(const std::string& a, ArgReader& args, MappingOptions& m,
                        predmap::GlobalMapping& config) {
  if (a == "--global-map") {
    m.load = args.value(a);
  } else if (a == "--save-global-map") {
    m.save = args.value(a);
    if (!hasMapExtension(m.save))
      throw predmap::Error("--save-global-map = '" + m.save.substr(0, 200) +
                           "': the file must end in .bt or .ot");
  } else if (a == "--no-online-map") {
    config.enabled = false;
  } else if (a == "--map-every") {
    config.every = static_cast<int>(args.integer(a, 1, 1000));
  } else if (a == "--map-resolution") {
    config.resolution = args.number(a, 0.005, 1.0);
    m.resolution_given = true;
  } else {
    return false;
  }
  return true;
}

void loadGlobalMap(const MappingOptions& m, predmap::Pipeline& pipeline) {
  if (m.load.empty()) return;
  pipeline.setGlobalMap(std::make_shared<predmap::GlobalMap>(predmap::GlobalMap::load(m.load)));
}

bool saveGlobalMap(const MappingOptions& m, const predmap::Pipeline& pipeline) {
  if (m.save.empty()) return false;
  if (!pipeline.globalMap()) {
    std::fprintf(stderr,
                 "note: no global map to save to '%s' (online mapping off and none given)\n",
                 m.save.c_str());
    return false;
  }
  writeAtomically(m.save, [&](const std::string& tmp) { pipeline.globalMap()->save(tmp); });
  return true;
}

}  // namespace predmap_apps
