#pragma once
/// \file top_view.h
/// \brief The simulator's height-grid mode and per-cell ground truth: the scene seen
/// straight from above at every cell centre.

#include <predmap/grid/grid_layer.h>
#include <predmap/sim/scene.h>

#include <cstdint>

namespace predmap {
namespace sim {

/// Ground truth of a grid: what each cell shows from above.
struct TopView {
  HeightGrid heights;  ///< true top-surface height (plus noise, if asked for)
  LabelGrid labels;    ///< 0 = floor, i + 1 = scene.objects[i]
  MaskGrid planar;     ///< 1 where the surface is a plane (floor, boxes, ramps, cylinder caps)
};

/// Casts a vertical ray at every cell centre. height_noise adds Gaussian noise of that
/// standard deviation (metres) to the heights, from the seed (the paper's noise protocol);
/// labels and planar stay exact. Throws predmap::Error for a negative or non-finite noise.
TopView renderTopView(const Scene& scene, const GridGeometry& grid, float height_noise = 0.f,
                      std::uint32_t seed = 1);

}  // namespace sim
}  // namespace predmap
