#pragma once
// predmap_process's command line: options, their parsing and validation, and --help.
#include "mapping_options.h"

#include <predmap/pipeline/pipeline_config.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <vector>

namespace predmap_apps {

struct StampedPose {
  double stamp = 0.0;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
};

struct Options {
  std::vector<std::filesystem::path> files;  // the input PCDs in name order
  std::string out;
  bool has_pose = false, level = false;
  bool origin_given = false;       // --origin: else a levelled first frame places the grid
  bool stop_on_bad_frame = false;  // else a bad frame is skipped and counted
  bool save_maps = false;          // --save-maps: frame_NNNN/maps.bin
  int image_scale = 1;             // --image-scale: pixels per cell along each side
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  std::vector<StampedPose> poses;  // from --poses, one per file
  double fps = 30.0;
  bool fps_given = false;      // --fps given: it wins over the stamps in the file names
  std::vector<double> stamps;  // from the files' names (see stampsFromFileNames), or empty
  MappingOptions mapping;
  predmap::PipelineConfig config;
};

/// Parses and validates argv into o; false if help was asked for. Throws predmap::Error
/// (one line, naming the option) for bad arguments or unreadable input.
bool parseProcessOptions(int argc, char** argv, Options& o);
void printProcessHelp(const char* argv0);

/// Reads a poses file: `stamp x y z qx qy qz qw` per line (as predmap_sim writes it);
/// blank lines and lines starting with # are skipped. Throws predmap::Error naming the file
/// and line for a malformed line, a non-finite value, a zero quaternion or a stamp that
/// does not increase.
std::vector<StampedPose> readPosesFile(const std::string& path);

}  // namespace predmap_apps
