#pragma once
/// \file grid_png.h
/// \brief PNG renderings of grids, for humans (like the paper's height-map figures).

#include <predmap/grid/grid_layer.h>

#include <cstdint>
#include <string>
#include <vector>

namespace predmap {

/// An 8-bit RGB image, row-major, row 0 at the top.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 3 * width * height
};

/// Colours heights with a perceptual ramp between min_z and max_z (dark blue low, yellow
/// high); unknown cells are black. The map's +y axis points up in the image, +x right.
/// If min_z >= max_z, the range of the known heights is used.
RgbImage renderHeights(const HeightGrid& grid, float min_z = 0.f, float max_z = 0.f);

/// The image with each pixel drawn as a factor x factor block (nearest neighbour): a grid's
/// images have a pixel per cell, 200 x 200 for the default grid, small on a screen. Throws
/// predmap::Error for a factor outside [1, kMaxImageScale] or a malformed image.
constexpr int kMaxImageScale = 16;
RgbImage upscaled(const RgbImage& image, int factor);

/// Writes an image as PNG. Throws predmap::Error when the file cannot be written.
void savePng(const std::string& path, const RgbImage& image);

}  // namespace predmap
