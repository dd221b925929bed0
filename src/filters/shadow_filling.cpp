#include <predmap/common/error.h>
#include <predmap/filters/shadow_filling.h>

namespace predmap {

std::size_t ShadowFilling::fill(HeightGrid& grid, const HeightGrid& raster,
                                MaskGrid& filled) const {
  if (raster.geometry() != grid.geometry())
    throw Error("ShadowFilling::fill: the raster's window (" + std::to_string(raster.rows()) +
                " x " + std::to_string(raster.cols()) + ") is not the grid's (" +
                std::to_string(grid.rows()) + " x " + std::to_string(grid.cols()) + ")");
  if (filled.geometry() != grid.geometry() || filled.size() != grid.size())
    filled.reset(grid.geometry(), 0);
  const auto take = grid.data().isNaN() && raster.data().isFinite();
  filled.data() = take.cast<std::uint8_t>();
  grid.data() = take.select(raster.data(), grid.data());
  return static_cast<std::size_t>(filled.data().cast<int>().sum());
}

}  // namespace predmap
