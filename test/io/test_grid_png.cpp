#include <predmap/common/error.h>
#include <predmap/io/grid_png.h>

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

using namespace predmap;

TEST(GridPng, RendersHeightsWithYUpAndUnknownBlack) {
  HeightGrid g(GridGeometry(Position(0, 0), 0.1f, 2, 3));
  g(0, 0) = 0.f;  // lowest, bottom-left of the image
  g(1, 2) = 1.f;  // highest, top-right
  const RgbImage img = renderHeights(g);
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  auto px = [&](int x, int y) { return &img.rgb[3 * (y * img.width + x)]; };
  EXPECT_EQ(px(0, 1)[0], 68);                             // viridis low
  EXPECT_EQ(px(2, 0)[0], 253);                            // viridis high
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

namespace {
// The heights of a rows x cols grid rising cell by cell (row-major), one cell unknown.
RgbImage rampImage(int rows, int cols, const Index& unknown) {
  HeightGrid g(GridGeometry(Position(0, 0), 0.1f, rows, cols));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) g(r, c) = 0.1f * (r * cols + c);
  g(unknown.row, unknown.col) = NAN;
  return renderHeights(g);
}
}  // namespace

TEST(GridPng, PixelsReadBackExactly) {
  const RgbImage img = rampImage(3, 5, Index(1, 1));
  const auto path = std::filesystem::temp_directory_path() / "predmap_test_readback.png";
  savePng(path.string(), img);
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
  png.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> back(PNG_IMAGE_SIZE(png));
  ASSERT_TRUE(png_image_finish_read(&png, nullptr, back.data(), 0, nullptr)) << png.message;
  EXPECT_EQ(png.width, 5u);
  EXPECT_EQ(png.height, 3u);
  EXPECT_EQ(back, img.rgb);
}

TEST(GridPng, AnImageOfTheWrongSizeIsAnError) {
  RgbImage img;
  img.width = 4;
  img.height = 2;
  img.rgb.assign(3 * 4 * 2 - 1, 0);
  const auto path = (std::filesystem::temp_directory_path() / "predmap_test_bad.png").string();
  EXPECT_THROW(savePng(path, img), Error);
  img.width = 0;
  img.rgb.clear();
  EXPECT_THROW(savePng(path, img), Error);
}

TEST(GridPng, UpscalingDrawsEachPixelAsABlock) {
  const RgbImage img = rampImage(2, 3, Index(1, 0));
  const RgbImage big = upscaled(img, 4);
  ASSERT_EQ(big.width, 12);
  ASSERT_EQ(big.height, 8);
  ASSERT_EQ(big.rgb.size(), 3u * 12 * 8);
  for (int y = 0; y < big.height; ++y)
    for (int x = 0; x < big.width; ++x)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(big.rgb[3 * (y * 12 + x) + k], img.rgb[3 * ((y / 4) * 3 + x / 4) + k])
            << "pixel (" << x << ", " << y << ")";
  EXPECT_EQ(upscaled(img, 1).rgb, img.rgb);
}

TEST(GridPng, AnUpscalingFactorOutOfRangeOrABadImageIsAnError) {
  const RgbImage img = renderHeights(HeightGrid(GridGeometry(Position(0, 0), 0.1f, 2, 2), 0.f));
  EXPECT_THROW(upscaled(img, 0), Error);
  EXPECT_THROW(upscaled(img, kMaxImageScale + 1), Error);
  EXPECT_THROW(upscaled(img, -3), Error);
  RgbImage bad = img;
  bad.rgb.pop_back();
  EXPECT_THROW(upscaled(bad, 2), Error);
}
