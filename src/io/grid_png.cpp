#include <predmap/common/error.h>
#include <predmap/io/grid_png.h>

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace predmap {

namespace {
// A few stops of the viridis colour map, interpolated linearly.
std::array<std::uint8_t, 3> ramp(float t) {
  static constexpr float stops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(t, 0.f, 1.f) * 4.f;
  const int i = std::min(static_cast<int>(t), 3);
  const float f = t - i;
  std::array<std::uint8_t, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[k] =
        static_cast<std::uint8_t>(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
  return c;
}
}  // namespace

RgbImage renderHeights(const HeightGrid& grid, float min_z, float max_z) {
  if (!(min_z < max_z)) {
    const auto known = grid.data().isFinite();
    min_z = known.any() ? known.select(grid.data(), INFINITY).minCoeff() : 0.f;
    max_z = known.any() ? known.select(grid.data(), -INFINITY).maxCoeff() : 1.f;
    if (!(min_z < max_z)) max_z = min_z + 1.f;
  }
  RgbImage img;
  img.width = grid.cols();
  img.height = grid.rows();
  img.rgb.assign(3 * grid.size(), 0);
  for (int r = 0; r < grid.rows(); ++r) {
    const float* h = grid.row(r);
    // Image row 0 is the top, i.e. the largest y: flip.
    std::uint8_t* out =
        img.rgb.data() + 3 * static_cast<std::size_t>(grid.rows() - 1 - r) * img.width;
    for (int c = 0; c < grid.cols(); ++c) {
      if (!std::isfinite(h[c])) continue;
      const auto col = ramp((h[c] - min_z) / (max_z - min_z));
      std::copy(col.begin(), col.end(), out + 3 * c);
    }
  }
  return img;
}

RgbImage upscaled(const RgbImage& image, int factor) {
  if (factor < 1 || factor > kMaxImageScale)
    throw Error("upscaled: factor " + std::to_string(factor) + " is not in [1, " +
                std::to_string(kMaxImageScale) + "]");
  if (image.width < 0 || image.height < 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * image.height)
    throw Error("upscaled: the image is " + std::to_string(image.width) + " x " +
                std::to_string(image.height) + " with " + std::to_string(image.rgb.size()) +
                " bytes (need 3 per pixel)");
  RgbImage out;
  out.width = image.width * factor;
  out.height = image.height * factor;
  out.rgb.resize(3 * static_cast<std::size_t>(out.width) * out.height);
  const std::size_t in_row = 3 * static_cast<std::size_t>(image.width),
                    out_row = 3 * static_cast<std::size_t>(out.width);
  for (int r = 0; r < image.height; ++r) {
    std::uint8_t* first = out.rgb.data() + static_cast<std::size_t>(r) * factor * out_row;
    const std::uint8_t* in = image.rgb.data() + static_cast<std::size_t>(r) * in_row;
    for (int c = 0; c < image.width; ++c)
      for (int k = 0; k < factor; ++k)
        std::copy(in + 3 * c, in + 3 * c + 3,
                  first + 3 * (static_cast<std::size_t>(c) * factor + k));
    for (int k = 1; k < factor; ++k) std::copy(first, first + out_row, first + k * out_row);
  }
  return out;
}

void savePng(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * image.height)
    throw Error("savePng: '" + path + "': the image is " + std::to_string(image.width) + " x " +
                std::to_string(image.height) + " with " + std::to_string(image.rgb.size()) +
                " bytes (need 3 per pixel, at least one pixel)");
  // libpng's simplified API reports every failure (unwritable file, full disk) in message.
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), 0, nullptr))
    throw Error("savePng: cannot write '" + path + "': " + png.message);
}

}  // namespace predmap
