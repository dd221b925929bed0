// predmap_process: project PCD clouds into height grids (projection, 3x3 median), and write
// each grid as an organized PCD and a PNG. PCL tools style: help, load, compute, save.
#include <predmap/common/error.h>
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/io/grid_pcd.h>
#include <predmap/io/grid_png.h>
#include <predmap/io/pcd_file.h>

#include <pcl/console/parse.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

namespace fs = std::filesystem;

namespace {

void printHelp(const char* argv0) {
  std::printf(
      "Usage: %s INPUT --out DIR [options]\n"
      "  INPUT               a PCD file, or a directory of PCD files processed in name order\n"
      "  --out DIR           output directory (DIR/frame_NNNN/grid.pcd and grid.png)\n"
      "Options:\n"
      "  --pose x,y,z,roll,pitch,yaw  sensor pose in the map frame (metres, radians);\n"
      "                      default: the PCD VIEWPOINT\n"
      "  --rows N --cols N   grid size in cells (default 200 x 200)\n"
      "  --resolution R      cell size in metres (default 0.02)\n"
      "  --origin x,y        map position of the grid's minimum corner (default 0.5,-2)\n"
      "  --band min,max      keep points with min <= z <= max in the map frame\n"
      "  --no-median         skip the 3x3 median filter\n"
      "  -h, --help          this text\n"
      "Writes per frame: grid.pcd (organized PointXYZ: cell centre x, y and height z, NaN\n"
      "unknown) and grid.png (heights coloured low blue to high yellow, unknown black).\n",
      argv0);
}

struct Options {
  std::string input, out;
  bool has_pose = false;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  int rows = 200, cols = 200;
  float resolution = 0.02f;
  Eigen::Vector2f origin{0.5f, -2.f};
  bool has_band = false;
  float band_min = 0.f, band_max = 0.f;
  bool median = true;
};

Eigen::Isometry3f poseFromXyzRpy(const std::vector<float>& v) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.translation() = Eigen::Vector3f(v[0], v[1], v[2]);
  T.linear() = (Eigen::AngleAxisf(v[5], Eigen::Vector3f::UnitZ()) *
                Eigen::AngleAxisf(v[4], Eigen::Vector3f::UnitY()) *
                Eigen::AngleAxisf(v[3], Eigen::Vector3f::UnitX()))
                   .toRotationMatrix();
  return T;
}

// The first argument that is neither an option nor an option's value.
std::string positionalArgument(int argc, char** argv) {
  static const std::vector<std::string> with_value = {"--out",  "--pose",   "--rows", "--cols",
                                                      "--resolution", "--origin", "--band"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (std::find(with_value.begin(), with_value.end(), a) != with_value.end())
      ++i;
    else if (a.empty() || a[0] != '-')
      return a;
  }
  return {};
}

Options parse(int argc, char** argv) {
  Options o;
  o.input = positionalArgument(argc, argv);
  pcl::console::parse_argument(argc, argv, "--out", o.out);
  std::vector<float> v;
  if (pcl::console::parse_x_arguments(argc, argv, "--pose", v) >= 0) {
    if (v.size() != 6) throw predmap::Error("--pose needs 6 values x,y,z,roll,pitch,yaw");
    o.pose = poseFromXyzRpy(v);
    o.has_pose = true;
  }
  pcl::console::parse_argument(argc, argv, "--rows", o.rows);
  pcl::console::parse_argument(argc, argv, "--cols", o.cols);
  pcl::console::parse_argument(argc, argv, "--resolution", o.resolution);
  if (pcl::console::parse_2x_arguments(argc, argv, "--origin", o.origin.x(), o.origin.y()) < -1)
    throw predmap::Error("--origin needs two values x,y");
  if (pcl::console::parse_2x_arguments(argc, argv, "--band", o.band_min, o.band_max) >= 0)
    o.has_band = true;
  o.median = !pcl::console::find_switch(argc, argv, "--no-median");
  if (o.input.empty()) throw predmap::Error("no INPUT given (a PCD file or a directory)");
  if (o.out.empty()) throw predmap::Error("no --out DIR given");
  return o;
}

std::vector<fs::path> inputFiles(const std::string& input) {
  std::vector<fs::path> files;
  if (fs::is_directory(input)) {
    for (const auto& e : fs::directory_iterator(input))
      if (e.is_regular_file() && e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw predmap::Error("directory '" + input + "' holds no .pcd files");
  } else if (fs::is_regular_file(input)) {
    files.emplace_back(input);
  } else {
    throw predmap::Error("INPUT '" + input + "' is neither a file nor a directory");
  }
  return files;
}

Eigen::Isometry3f viewpointPose(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = cloud.sensor_orientation_.normalized().toRotationMatrix();
  T.translation() = cloud.sensor_origin_.head<3>();
  return T;
}

void processFile(const fs::path& file, const fs::path& dir, const Options& o,
                 predmap::HeightGridProjection<pcl::PointXYZ>& proj,
                 predmap::MedianFilter3x3& median) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  predmap::loadPcd(file.string(), *cloud);
  Eigen::Isometry3f pose = o.pose;
  if (!o.has_pose) {
    pose = viewpointPose(*cloud);
    if (pose.isApprox(Eigen::Isometry3f::Identity()))
      std::cerr << "warning: " << file.string()
                << " has an identity VIEWPOINT: heights are in the sensor frame; pass --pose\n";
  }
  proj.setInputCloud(cloud);
  proj.setSensorPose(pose);
  predmap::HeightGrid grid;
  const auto t0 = std::chrono::steady_clock::now();
  proj.filter(grid);
  if (o.median) median.filter(grid, grid);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  fs::create_directories(dir);
  predmap::saveGridPCD((dir / "grid.pcd").string(), grid);
  predmap::savePng((dir / "grid.png").string(), predmap::renderHeights(grid));
  std::cerr << file.filename().string() << ": " << cloud->size() << " points -> "
            << grid.countKnown() << " / " << grid.size() << " known cells in " << ms
            << " ms -> " << dir.string() << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || pcl::console::find_switch(argc, argv, "-h") ||
      pcl::console::find_switch(argc, argv, "--help")) {
    printHelp(argv[0]);
    return argc < 2 ? 2 : 0;
  }
  try {
    const Options o = parse(argc, argv);
    predmap::HeightGridProjection<pcl::PointXYZ> proj;
    proj.setGridGeometry(predmap::GridGeometry(o.origin, o.resolution, o.rows, o.cols));
    if (o.has_band) proj.setHeightBand(o.band_min, o.band_max);
    predmap::MedianFilter3x3 median;
    const auto files = inputFiles(o.input);
    for (std::size_t i = 0; i < files.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04zu", i);
      processFile(files[i], fs::path(o.out) / name, o, proj, median);
    }
  } catch (const std::exception& e) {
    std::cerr << "predmap_process: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
