// Writes the fuzzers' seed corpora: small PCD files in each encoding cut from a bundled
// frame, grids for the pipeline target, argument vectors for the options target, and
// small saved prediction map sets for the prediction_maps target.
// Usage: predmap_fuzz_seeds FRAME.pcd OUT_DIR  (writes OUT_DIR/{pcd,pipeline,options,maps}/)
#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

void pcdSeeds(const std::string& frame, const fs::path& dir) {
  pcl::PointCloud<pcl::PointXYZ> full, small(16, 12);
  predmap::loadPcd(frame, full);
  for (std::uint32_t r = 0; r < small.height; ++r)
    for (std::uint32_t c = 0; c < small.width; ++c)
      small(c, r) = full(c * full.width / small.width, r * full.height / small.height);
  small.sensor_origin_ = full.sensor_origin_;
  small.sensor_orientation_ = full.sensor_orientation_;
  predmap::savePcd((dir / "compressed.pcd").string(), small);
  pcl::PCDWriter().writeBinary((dir / "binary.pcd").string(), small);
  pcl::PCDWriter().writeASCII((dir / "ascii.pcd").string(), small);
  pcl::PointCloud<pcl::PointXYZRGBA> rgba;
  pcl::copyPointCloud(small, rgba);
  pcl::PCDWriter().writeBinaryCompressed((dir / "rgba.pcd").string(), rgba);
}

void pipelineSeeds(const fs::path& dir) {
  // A 20 x 20 grid of floor with a box, over three frames in which the box moves.
  for (int variant = 0; variant < 2; ++variant) {
    std::string b = {char(17), char(17), char(1), char(variant)};
    for (int f = 0; f < 3; ++f) {
      b += char(f % 4);
      for (int r = 0; r < 20; ++r)
        for (int c = 0; c < 20; ++c) {
          const bool box = r >= 6 && r < 12 && c >= 4 + 3 * f && c < 10 + 3 * f;
          b += char(box ? 120 : (variant && c > 16 ? 255 : 100));
        }
    }
    writeBytes(dir / ("grid" + std::to_string(variant)), b);
  }
}

void optionSeeds(const fs::path& dir) {
  const std::vector<std::pair<char, std::vector<std::string>>> cases = {
      {0, {"pcd/fig5", "--poses", "pcd/fig5/poses.txt", "--out", "out"}},
      {0,
       {"in.pcd", "--pose",       "0",    "0",      "1.65", "-2.35",    "0",      "-1.57",  "--fps",
        "15",     "--resolution", "0.02", "--maps", "20",   "--origin", "0.5,-2", "--band", "-1",
        "2.5",    "--out",        "o"}},
      {1,
       {"--scenario", "fig5", "--frames", "10", "--qvga", "--noise", "0.003", "--seed", "3",
        "--out", "o"}},
      {2,
       {"--scenario", "gap", "--start", "0.65", "0", "0", "--goal", "3.65", "0", "0", "--budget",
        "100", "--observe", "1", "--out", "o"}},
      {3,
       {"--replay", "pcd/fig5", "--rate", "60", "--loop", "--headless", "--frames", "10",
        "--png-every", "5"}},
  };
  int n = 0;
  for (const auto& [parser, args] : cases) {
    std::string b(1, parser);
    for (std::size_t k = 0; k < args.size(); ++k) b += (k ? std::string(1, '\0') : "") + args[k];
    writeBytes(dir / ("args" + std::to_string(n++)), b);
  }
}

// 16 x 16 grids of floor with a box that slides (a dynamic object: templates and
// placements) or stands (none), saved after a few frames.
void mapSeeds(const fs::path& dir) {
  for (int moving = 0; moving < 2; ++moving) {
    predmap::PipelineConfig config;
    config.grid =
        predmap::GridGeometry(predmap::Position(0.f, 0.f), 0.05f, 16, 16);  // under -max_len
    config.prediction.maps = 2;  // and small templates: the seeds stay under -max_len
    config.prediction.max_growth = 0.05f;
    config.prediction.inflation_radius = 0.05f;
    predmap::Pipeline pipeline(config);
    predmap::PredictionMapSet::ConstPtr set;
    for (int f = 0; f < 12; ++f) {
      predmap::HeightGrid g(config.grid, 0.f);
      const int shift = moving ? f / 2 : 0;
      for (int r = 5; r < 10; ++r)
        for (int c = 2 + shift; c < 7 + shift; ++c) g(r, c) = 0.2f;
      set = pipeline.update(g, f / 30.0);
    }
    std::ofstream out(dir / ("maps" + std::to_string(moving) + ".bin"), std::ios::binary);
    set->save(out);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: " << argv[0] << " FRAME.pcd OUT_DIR\n";
    return 2;
  }
  const fs::path out(argv[2]);
  for (const char* sub : {"pcd", "pipeline", "options", "maps"}) fs::create_directories(out / sub);
  try {
    pcdSeeds(argv[1], out / "pcd");
  } catch (const std::exception& e) {
    std::cerr << "predmap_fuzz_seeds: " << e.what() << "\n";
    return 2;
  }
  pipelineSeeds(out / "pipeline");
  optionSeeds(out / "options");
  try {
    mapSeeds(out / "maps");
  } catch (const std::exception& e) {
    std::cerr << "predmap_fuzz_seeds: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
