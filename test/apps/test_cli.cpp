// The programs' option parsing (apps/cli.h and each program's parser): numbers that do not
// parse, trail junk, are not finite or are out of range, and unknown options are errors
// that name the option.
#include "cli.h"
#include "frame_checks.h"
#include "input_files.h"
#include "output_files.h"
#include "plan_options.h"
#include "process_options.h"
#include "sim_options.h"
#include "viewer_options.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

using namespace predmap_apps;

namespace {

// args as a main's argv (null-terminated; the pointers are into args).
std::vector<char*> argvOf(std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return argv;
}

// Runs parse on {"prog", args...}; returns the error message ("" if it parsed).
std::string errorOf(const std::function<void(int, char**)>& parse, std::vector<std::string> args) {
  args.insert(args.begin(), "prog");
  std::vector<char*> argv = argvOf(args);
  try {
    parse(static_cast<int>(args.size()), argv.data());
  } catch (const predmap::Error& e) {
    return e.what();
  }
  return "";
}

void expectError(const std::function<void(int, char**)>& parse,
                 const std::vector<std::string>& args, const std::string& names) {
  const std::string m = errorOf(parse, args);
  ASSERT_FALSE(m.empty()) << "accepted: " << ::testing::PrintToString(args);
  EXPECT_NE(m.find(names), std::string::npos) << m;
}

TEST(Cli, NumbersParseCompletelyFiniteAndInRange) {
  EXPECT_EQ(parseNumber("--x", "1.5", 0, 2), 1.5);
  EXPECT_EQ(parseNumber("--x", "-1e-3", -1, 1), -1e-3);
  for (const char* bad : {"", " 1", "1 ", "1x", "x", "nan", "inf", "-inf", "1e400", "0x", "1,5"})
    EXPECT_THROW(parseNumber("--x", bad, -10, 10), predmap::Error) << "'" << bad << "'";
  EXPECT_THROW(parseNumber("--x", "3", 0, 2), predmap::Error);
  EXPECT_EQ(parseInteger("--n", "42", 0, 100), 42);
  EXPECT_EQ(parseInteger("--n", "1e2", 0, 100), 100);
  for (const char* bad : {"1.5", "-1", "1e20", "4294967296", "abc"})
    EXPECT_THROW(parseInteger("--n", bad, 0, 4294967295LL), predmap::Error) << bad;
  try {
    parseNumber("--rate", "1e-30", 0.1, 1000);
    FAIL();
  } catch (const predmap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("--rate = '1e-30' is outside [0.1, 1000]"),
              std::string::npos)
        << e.what();
  }
}

TEST(Cli, ProcessOptions) {
  const auto parse = [](int argc, char** argv) {
    Options o;
    parseProcessOptions(argc, argv, o);
  };
  const std::string pcd = std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5";
  EXPECT_EQ(errorOf(parse, {pcd, "--out", "o", "--fps", "15", "--pose", "0,0,1.65,0,0.7,0"}), "");
  expectError(parse, {pcd, "--out", "o", "--resolution", "1e-7"}, "--resolution");
  {
    Options o;
    std::vector<std::string> args = {"predmap_process", pcd,   "--out",          "o",
                                     "--step-height",   "0.3", "--valley-depth", "0"};
    parseProcessOptions(static_cast<int>(args.size()), argvOf(args).data(), o);
    EXPECT_FLOAT_EQ(o.config.detection.step_height, 0.3f);
    EXPECT_EQ(o.config.detection.valley_depth, 0.f);
  }
  expectError(parse, {pcd, "--out", "o", "--valley-depth", "-1"}, "--valley-depth");
  expectError(parse, {pcd, "--out", "o", "--rows", "2.5"}, "--rows");
  expectError(parse, {pcd, "--out", "o", "--maps", "64"}, "--maps");
  expectError(parse, {pcd, "--out", "o", "--fps"}, "--fps needs a value");
  expectError(parse, {pcd, "--out", "o", "--pose", "1", "2"}, "--pose");
  expectError(parse, {pcd, "--out", "o", "--bogus"}, "--bogus");
  expectError(parse, {pcd, "--out", "o", "--poses", pcd}, "not a regular file");
  expectError(parse, {pcd, "--out", "o", "--resolution", "0.001", "--inflation", "1"}, "cells");
  // Found by the options fuzzer: a path too long for the OS threw std::filesystem_error.
  const std::string long_path(5000, 'a');
  expectError(parse, {long_path, "--out", "o"}, "neither a file nor a directory");
  expectError(parse, {pcd, "--out", "o", "--poses", long_path}, "not a regular file");
}

// PCL's OpenNI grabber names its frames by their ISO time: predmap_process takes the stamps
// from there unless --poses or --fps says otherwise (the real sequence is 4 fps, not 30).
TEST(Cli, StampsFromGrabberFileNames) {
  using Paths = std::vector<std::filesystem::path>;
  const auto stamps = stampsFromFileNames({"d/frame_20121214T142255.814212.pcd",
                                           "d/frame_20121214T142256.068683.pcd",
                                           "frame_20121214T142256.332395.pcd"});
  ASSERT_EQ(stamps.size(), 3u);
  EXPECT_EQ(stamps[0], 0.0);
  EXPECT_NEAR(stamps[1], 0.254471, 1e-6);
  EXPECT_NEAR(stamps[2], 0.518183, 1e-6);
  // Across midnight and a year's end; whole seconds and a comma as the decimal mark.
  const auto night = stampsFromFileNames({"a_20121231T235959,5.pcd", "b_20130101T000000.pcd"});
  ASSERT_EQ(night.size(), 2u);
  EXPECT_NEAR(night[1], 0.5, 1e-9);
  // Any name without a stamp, an impossible date or stamps that do not increase: none.
  EXPECT_TRUE(stampsFromFileNames(Paths{"frame_0000.pcd", "frame_0001.pcd"}).empty());
  EXPECT_TRUE(stampsFromFileNames(Paths{"x_20121214T142255.pcd", "frame_0001.pcd"}).empty());
  EXPECT_TRUE(stampsFromFileNames(Paths{"x_20121314T142255.pcd"}).empty());
  EXPECT_TRUE(stampsFromFileNames(Paths{"x_20121214T142255.pcd", "y_20121214T142255.pcd"}).empty());
  EXPECT_TRUE(stampsFromFileNames(Paths{"x_2012121T142255.pcd"}).empty());

  // predmap_process: file-name stamps by default, --fps wins, fig5's names have none.
  std::filesystem::create_directories("stamps_dir");
  for (const char* n : {"frame_20121214T142255.814212.pcd", "frame_20121214T142256.068683.pcd"})
    std::ofstream(std::string("stamps_dir/") + n) << "not a cloud: only the names count here";
  const auto parsed = [](std::vector<std::string> args) {
    args.insert(args.begin(), "prog");
    Options o;
    parseProcessOptions(static_cast<int>(args.size()), argvOf(args).data(), o);
    return o;
  };
  EXPECT_EQ(parsed({"stamps_dir", "--out", "o"}).stamps.size(), 2u);
  EXPECT_TRUE(parsed({"stamps_dir", "--out", "o", "--fps", "15"}).stamps.empty());
  EXPECT_TRUE(parsed({std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5", "--out", "o"}).stamps.empty());
}

TEST(Cli, SimPlanViewerOptions) {
  EXPECT_EQ(errorOf(parseSimOptions,
                    {"--scenario", "gap", "--frames", "3", "--out", "o", "--seed", "4294967295"}),
            "");
  expectError(parseSimOptions, {"--scenario", "gap", "--frames", "abc", "--out", "o"}, "--frames");
  expectError(parseSimOptions, {"--scenario", "gap", "--frames", "1", "--out", "o", "--seed", "x"},
              "--seed");
  expectError(parseSimOptions, {"--scenario", "gap", "--frames", "1", "--out", "o", "--nope"},
              "--nope");
  expectError(parseSimOptions, {"--scenario", "gap", "--out", "o"}, "--frames");
  EXPECT_EQ(errorOf(parsePlanOptions, {"--scenario", "gap", "--out", "o", "--goal", "3,0,0"}), "");
  expectError(parsePlanOptions, {"--scenario", "gap", "--out", "o", "--observe", "1e9"},
              "--observe");
  expectError(parsePlanOptions, {"--scenario", "gap", "--out", "o", "--seed", "-1"}, "--seed");
  expectError(parsePlanOptions, {"--scenario", "gap", "--out", "o", "--seed", "1e30"}, "--seed");
  expectError(parsePlanOptions, {"--scenario", "gap", "--pcd", "d", "--out", "o"}, "one of");
  EXPECT_EQ(errorOf(parseViewerOptions, {"--replay", "d", "--rate", "60", "--loop"}), "");
  expectError(parseViewerOptions, {"--rate", "1e-30"}, "--rate");
  expectError(parseViewerOptions, {"--frames", "1e20"}, "--frames");
  expectError(parseViewerOptions, {"--png-every", "1e20"}, "--png-every");
  expectError(parseViewerOptions, {"--stop-on-bad-frame"}, "--replay");
  // The planning options are one parser in predmap_plan and the viewer.
  EXPECT_EQ(errorOf(parseViewerOptions, {"--replay", "d", "--goal", "3", "0", "0", "--static"}),
            "");
  expectError(parseViewerOptions, {"--goal", "9", "0", "0"}, "--goal (9, 0) lies outside the grid");
  expectError(parseViewerOptions, {"--goal", "2", "0", "0", "--start", "0", "0", "0"},
              "--start (0, 0) lies outside the grid");
  expectError(parseViewerOptions, {"--expansions", "0"}, "--expansions");
  expectError(parseViewerOptions, {"--budget", "nan"}, "--budget");
  expectError(parsePlanOptions, {"--scenario", "gap", "--out", "o", "--expansions", "1e20"},
              "--expansions");
  PlanOptions plan;
  EXPECT_EQ(errorOf([&](int argc, char** argv) { plan = parsePlanOptions(argc, argv); },
                    {"--scenario", "gap", "--out", "o", "--static", "--goal", "2", "0.5", "0",
                     "--expansions", "500"}),
            "");
  EXPECT_EQ(plan.planning.params.mode, predmap::FootstepPlanner::Mode::Static);
  EXPECT_EQ(plan.planning.params.max_expansions, 500);
  EXPECT_FLOAT_EQ(plan.planning.goal.y, 0.5f);
  EXPECT_TRUE(plan.planning.goal_given);
}

// predmap_process, predmap_plan --pcd and the viewer read the grid and threshold options
// with one parser: the same arguments give the same pipeline.
TEST(Cli, PipelineOptionsAreTheSameInEveryProgram) {
  const std::vector<std::string> same = {
      "--rows",      "100",      "--cols",      "150",    "--resolution",
      "0.03",        "--origin", "1,-1",        "--band", "-0.5,2",
      "--max-slope", "30",       "--time-step", "0.25",   "--no-median",
      "--map-every", "3"};
  const auto with = [&](std::vector<std::string> head) {
    head.insert(head.end(), same.begin(), same.end());
    return head;
  };
  const std::string pcd = std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5";
  std::vector<predmap::PipelineConfig> configs;
  const auto keep = [&](auto parse) {
    return [&, parse](int argc, char** argv) { configs.push_back(parse(argc, argv)); };
  };
  EXPECT_EQ(errorOf(keep([](int argc, char** argv) {
                      Options o;
                      parseProcessOptions(argc, argv, o);
                      return o.config;
                    }),
                    with({pcd, "--out", "o"})),
            "");
  EXPECT_EQ(errorOf(keep([](int argc, char** argv) { return parsePlanOptions(argc, argv).config; }),
                    with({"--pcd", pcd, "--out", "o"})),
            "");
  EXPECT_EQ(
      errorOf(keep([](int argc, char** argv) { return parseViewerOptions(argc, argv).config; }),
              with({"--replay", pcd})),
      "");
  ASSERT_EQ(configs.size(), 3u);
  for (const predmap::PipelineConfig& c : configs) {
    EXPECT_EQ(c.grid, predmap::GridGeometry(predmap::Position(1.f, -1.f), 0.03f, 100, 150));
    EXPECT_FLOAT_EQ(c.height_band_min, -0.5f);
    EXPECT_FLOAT_EQ(c.height_band_max, 2.f);
    EXPECT_FALSE(c.median_filter);
    EXPECT_FLOAT_EQ(c.segmentation.max_slope_deg, 30.f);
    EXPECT_DOUBLE_EQ(c.prediction.time_step, 0.25);
    EXPECT_EQ(c.mapping.every, 3);
  }
  // Validated the same way, and only where a pipeline runs on clouds.
  expectError(parsePlanOptions,
              {"--pcd", pcd, "--out", "o", "--resolution", "0.001", "--inflation", "1"}, "cells");
  expectError(parseViewerOptions, {"--resolution", "0.001", "--inflation", "1"}, "cells");
  expectError(parsePlanOptions, {"--scenario", "gap", "--out", "o", "--rows", "100"}, "need --pcd");
  expectError(parsePlanOptions, {"--pcd", pcd, "--out", "o", "--rows", "0"}, "--rows");
}

// predmap_process's options for the bundled sequence and an output directory, then extra.
Options processOptions(const std::vector<std::string>& extra) {
  std::vector<std::string> a = {"predmap_process", std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5",
                                "--out", "o"};
  a.insert(a.end(), extra.begin(), extra.end());
  Options o;
  parseProcessOptions(static_cast<int>(a.size()), argvOf(a).data(), o);
  return o;
}

// --origin is said, so that only a grid left at its default follows a levelled first frame.
TEST(Cli, AGivenOriginIsKnown) {
  EXPECT_FALSE(processOptions({}).origin_given);
  EXPECT_TRUE(processOptions({"--origin", "0.5,-2"}).origin_given);
  std::vector<std::string> plan = {"predmap_plan", "--pcd",
                                   std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5", "--out", "o"};
  EXPECT_FALSE(parsePlanOptions(static_cast<int>(plan.size()), argvOf(plan).data()).origin_given);
  // Without --origin the grid is centred across the camera's axis, whatever its size.
  const auto grid = [](const std::vector<std::string>& extra) {
    return processOptions(extra).config.grid;
  };
  EXPECT_EQ(grid({}), predmap::GridGeometry(predmap::Position(0.5f, -2.f), 0.02f, 200, 200));
  EXPECT_EQ(grid({"--resolution", "0.005"}),
            predmap::GridGeometry(predmap::Position(0.5f, -0.5f), 0.005f, 200, 200));
  EXPECT_EQ(grid({"--rows", "100", "--cols", "300"}),
            predmap::GridGeometry(predmap::Position(0.5f, -1.f), 0.02f, 100, 300));
  EXPECT_EQ(grid({"--rows", "100", "--origin", "1,-3"}),
            predmap::GridGeometry(predmap::Position(1.f, -3.f), 0.02f, 100, 200));
}

// The global map's default voxels (5 cm) are fitted to a fine grid's cells (at most 10 of
// them); a --map-resolution that does not fit is an error naming it.
TEST(Cli, TheMapsDefaultVoxelsFitAFineGrid) {
  const auto voxel = [](const std::vector<std::string>& extra) {
    return processOptions(extra).config.mapping.resolution;
  };
  EXPECT_DOUBLE_EQ(voxel({}), 0.05);
  EXPECT_NEAR(voxel({"--resolution", "0.005"}), 0.05, 1e-6);  // exactly 10 cells
  EXPECT_NEAR(voxel({"--resolution", "0.001"}), 0.01, 1e-6);
  EXPECT_NEAR(voxel({"--resolution", "0.5"}), 0.125, 1e-6);  // a quarter of a cell
  EXPECT_NEAR(voxel({"--resolution", "0.001", "--map-resolution", "0.008"}), 0.008, 1e-9);
  const std::string pcd = std::string(PREDMAP_SOURCE_DIR) + "/pcd/fig5";
  const auto parse = [](int argc, char** argv) {
    Options o;
    parseProcessOptions(argc, argv, o);
  };
  expectError(parse, {pcd, "--out", "o", "--resolution", "0.001", "--map-resolution", "0.05"},
              "--map-resolution 0.05 does not fit the grid's 0.001 m cells");
  EXPECT_EQ(errorOf(parse, {pcd, "--out", "o", "--resolution", "0.001", "--map-resolution", "0.05",
                            "--no-online-map"}),
            "");
}

// A levelled frame whose points come nearer than the default grid's near edge (0.5 m) moves
// the grid toward the camera by whole cells to its nearest 1% of points; points outside
// the grid's rows or the height band do not count.
TEST(FrameChecks, ALevelledGridStartsAtItsNearestPoints) {
  const predmap::GridGeometry grid(predmap::Position(0.5f, -2.f), 0.02f, 200, 200);
  const Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const auto add = [&](float x0, float x1, float y, float z, int n) {
    for (int i = 0; i < n; ++i)
      cloud.push_back(pcl::PointXYZ(x0 + (x1 - x0) * static_cast<float>(i) / n, y, z));
  };
  EXPECT_EQ(nearEdgeMove(cloud, pose, grid, -1.f, 2.5f), predmap::Index::Zero());  // empty
  add(0.8f, 2.f, 0.f, 0.f, 1000);  // a floor from 0.8 m: the default edge stays
  EXPECT_EQ(nearEdgeMove(cloud, pose, grid, -1.f, 2.5f), predmap::Index::Zero());
  add(0.f, 0.3f, 3.f, 0.f, 500);  // beside the grid's rows
  add(0.f, 0.3f, 0.f, 5.f, 500);  // above the band
  add(0.f, 0.3f, NAN, 0.f, 500);  // not finite
  EXPECT_EQ(nearEdgeMove(cloud, pose, grid, -1.f, 2.5f), predmap::Index::Zero());
  add(0.3f, 0.8f, 0.5f, 0.f, 500);  // a table top from 0.3 m: 10 cells nearer
  const predmap::Index move = nearEdgeMove(cloud, pose, grid, -1.f, 2.5f);
  EXPECT_EQ(move.row, 0);
  EXPECT_LE(move.col, -10);
  EXPECT_GE(move.col, -11);  // the nearest 1%: 15 of 1500 points, within 1.5 cm of 0.3 m
  // The same cloud seen from a camera 1 m further back.
  Eigen::Isometry3f back = Eigen::Isometry3f::Identity();
  back.translation().x() = -1.f;
  EXPECT_LE(nearEdgeMove(cloud, back, grid, -1.f, 2.5f).col, -60);
}

TEST(OutputFiles, WrittenAtomicallyOrNotAtAll) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "predmap_test_output_files";
  fs::create_directories(dir);
  const std::string path = (dir / "a.json").string();
  writeTextAtomically(path, "{\"v\": 1}\n");
  EXPECT_THROW(writeAtomically(path,
                               [](const std::string& tmp) {
                                 std::ofstream(tmp) << "{\"v\": ";  // half-written, then fails
                                 throw predmap::Error("disk full");
                               }),
               predmap::Error);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "{\"v\": 1}\n");  // the old file, complete
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporary left behind
  fs::remove_all(dir);
}

}  // namespace
