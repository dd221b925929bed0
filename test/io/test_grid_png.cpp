#include <predmap/common/error.h>
#include <predmap/io/grid_png.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace predmap;

TEST(GridPng, RendersHeightsWithYUpAndUnknownBlack) {
  HeightGrid g(GridGeometry(Position(0, 0), 0.1f, 2, 3));
  g(0, 0) = 0.f;  // lowest, bottom-left of the image
  g(1, 2) = 1.f;  // highest, top-right
  const RgbImage img = renderHeights(g);
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  auto px = [&](int x, int y) { return &img.rgb[3 * (y * img.width + x)]; };
  EXPECT_EQ(px(0, 1)[0], 68);   // viridis low
  EXPECT_EQ(px(2, 0)[0], 253);  // viridis high
  EXPECT_EQ(px(1, 0)[0] + px(1, 0)[1] + px(1, 0)[2], 0);  // unknown
}

TEST(GridPng, WritesAPngFileOrNamesThePath) {
  HeightGrid g(GridGeometry(Position(0, 0), 0.1f, 4, 4), 0.5f);
  const auto path = std::filesystem::temp_directory_path() / "predmap_test_grid.png";
  savePng(path.string(), renderHeights(g));
  std::ifstream f(path, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_THROW(savePng("/nonexistent_dir/a.png", renderHeights(g)), Error);
}
