#include "pipeline_options.h"

#include <predmap/pipeline/pipeline.h>

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>

namespace predmap_apps {

const char* const kPipelineHelp =
    "Grid:\n"
    "  --rows N --cols N      grid size in cells (default 200 x 200)\n"
    "  --resolution R         cell size, m (default 0.02)\n"
    "  --origin x y           map position of the grid's minimum corner (default x 0.5,\n"
    "                         y centring the grid on y = 0: -2 for 200 rows of 2 cm;\n"
    "                         predmap_process and predmap_plan bring x nearer where a\n"
    "                         levelled first frame's points are nearer)\n"
    "  --band min max         keep points with min <= z <= max in the map frame (default -1 2.5)\n"
    "  --no-median            skip the 3x3 median filter\n"
    "  --depth-noise K        the camera's depth noise, K z^2 at depth z: where it exceeds\n"
    "                         half a cell, an organized cloud's depth is averaged over\n"
    "                         like 3x3 neighbours before the projection (default 0.0025;\n"
    "                         0: off, for noise-free clouds)\n"
    "  --follow               move the grid with the camera (by whole cells, its centre kept\n"
    "                         --follow-ahead M ahead, default 2.5, once it is off by more than\n"
    "                         --follow-margin M, default 0.25); --origin is where it starts\n"
    "Segmentation:\n"
    "  --seed-angle DEG       seed test angle (default 22)\n"
    "  --grow-angle DEG       growing test angle (default 28)\n"
    "  --max-slope DEG        steepest planar surface (default 42)\n"
    "  --max-deviation M      planar segments' largest plane deviation (default 0.02)\n"
    "  --min-planar-cells N   smaller regions are non-planar (default 50)\n"
    "Objects and tracking:\n"
    "  --min-area M2 --max-area M2   object size range (default 0.005 1.5)\n"
    "  --min-rise M           objects rise this far above the floor (default 0.03)\n"
    "  --range-rise K         ... and K d^2 at d metres from the camera (default 0.0025:\n"
    "                         its depth noise; 0: off)\n"
    "  --step-height M        a low part beside one this much higher is an object of its\n"
    "                         own (default 0.25)\n"
    "  --valley-depth M       two peaks this far above the saddle between them are two\n"
    "                         objects (default 0.4; 0: never)\n"
    "  --static-distance M    tracks that move less are static (default 0.03)\n"
    "Prediction maps:\n"
    "  --time-step S          seconds between maps (default 0.5)\n"
    "  --inflation M          edge distances are capped here (default 0.15)\n"
    "  --uncertainty-scale F  footprint growth per unit of motion uncertainty (default 1;\n"
    "                         0 = the paper's footprints)\n"
    "  --early-stop F         also place a passive object where it stops if it decelerates\n"
    "                         F standard errors harder than fitted (default 2; 0: off)\n";

bool parsePipelineOption(const std::string& a, ArgReader& args, GridOptions& grid,
                         predmap::PipelineConfig& c) {
  // Every number has a range that keeps a run finite and every stage's work bounded.
  struct Scalar {
    double min, max;
    std::function<void(double)> set;
  };
  const std::map<std::string, Scalar> scalars = {
      {"--resolution", {0.001, 1.0, [&](double v) { grid.resolution = v; }}},
      {"--seed-angle", {0, 90, [&](double v) { c.segmentation.seed_angle_deg = v; }}},
      {"--grow-angle", {0, 90, [&](double v) { c.segmentation.grow_angle_deg = v; }}},
      {"--max-slope", {0, 90, [&](double v) { c.segmentation.max_slope_deg = v; }}},
      {"--depth-noise", {0, 1, [&](double v) { c.depth_smoothing = static_cast<float>(v); }}},
      {"--max-deviation", {0, 1, [&](double v) { c.segmentation.max_deviation = v; }}},
      {"--min-area", {0, 1e4, [&](double v) { c.detection.min_area = v; }}},
      {"--max-area", {0, 1e4, [&](double v) { c.detection.max_area = v; }}},
      {"--min-rise", {0, 10, [&](double v) { c.detection.min_rise = v; }}},
      {"--range-rise", {0, 1, [&](double v) { c.detection.range_rise = v; }}},
      {"--step-height", {0, 10, [&](double v) { c.detection.step_height = v; }}},
      {"--valley-depth", {0, 10, [&](double v) { c.detection.valley_depth = v; }}},
      {"--static-distance", {0, 100, [&](double v) { c.motion.static_distance = v; }}},
      {"--time-step", {0.01, 60, [&](double v) { c.prediction.time_step = v; }}},
      {"--inflation", {0, 10, [&](double v) { c.prediction.inflation_radius = v; }}},
      {"--uncertainty-scale", {0, 100, [&](double v) { c.prediction.uncertainty_scale = v; }}},
      {"--early-stop", {0, 10, [&](double v) { c.prediction.early_stop_sigmas = v; }}},
      {"--follow-ahead", {-100, 100, [&](double v) { c.follow.ahead = static_cast<float>(v); }}},
      {"--follow-margin", {0, 100, [&](double v) { c.follow.margin = static_cast<float>(v); }}},
  };
  struct Count {
    long long min, max;
    std::function<void(long long)> set;
  };
  const std::map<std::string, Count> counts = {
      {"--rows", {1, 10000, [&](long long v) { grid.rows = static_cast<int>(v); }}},
      {"--cols", {1, 10000, [&](long long v) { grid.cols = static_cast<int>(v); }}},
      {"--min-planar-cells",
       {1, 10000000, [&](long long v) { c.segmentation.min_planar_cells = static_cast<int>(v); }}},
  };
  constexpr double kFar = 1e6;  // metres: any real map lies inside
  if (auto it = scalars.find(a); it != scalars.end()) {
    it->second.set(args.number(a, it->second.min, it->second.max));
  } else if (auto ct = counts.find(a); ct != counts.end()) {
    ct->second.set(args.integer(a, ct->second.min, ct->second.max));
  } else if (a == "--origin") {
    const auto v = args.numbers(a, 2, -kFar, kFar);
    grid.origin = Eigen::Vector2f(static_cast<float>(v[0]), static_cast<float>(v[1]));
    grid.origin_given = true;
  } else if (a == "--band") {
    const auto v = args.numbers(a, 2, -1000, 1000);
    c.height_band_min = static_cast<float>(v[0]), c.height_band_max = static_cast<float>(v[1]);
  } else if (a == "--no-median") {
    c.median_filter = false;
  } else if (a == "--follow") {
    c.follow.enabled = true;
  } else {
    return false;
  }
  return true;
}

void finishPipelineOptions(const GridOptions& grid, const MappingOptions& mapping,
                           predmap::PipelineConfig& config) {
  // Without --origin the grid is centred across the camera's axis (map y = 0) whatever its
  // size: a fixed y = -2 put a 1 m grid (--resolution 0.005) beside the view.
  const Eigen::Vector2f origin =
      grid.origin_given ? grid.origin
                        : Eigen::Vector2f(grid.origin.x(),
                                          static_cast<float>(-0.5 * grid.rows * grid.resolution));
  config.grid = predmap::GridGeometry(origin, static_cast<float>(grid.resolution), grid.rows,
                                      grid.cols);  // validates
  const double cell = config.grid.resolution(), lo = cell / 4, hi = 10 * cell;
  double& voxel = config.mapping.resolution;
  if (!mapping.resolution_given) {
    voxel = std::clamp(voxel, lo, hi);  // a 5 mm grid maps at 5 cm, a 1 mm grid at 1 cm
  } else if (config.mapping.enabled && !predmap::Pipeline::voxelsFitCells(voxel, cell)) {
    std::ostringstream s;
    s << "--map-resolution " << voxel << " does not fit the grid's " << cell
      << " m cells (--resolution): it must be within [" << lo << ", " << hi << "] m";
    throw predmap::Error(s.str());
  }
  predmap::Pipeline check(config);  // validates every stage's parameters
}

}  // namespace predmap_apps
