#pragma once
/// \file hole_filling.h
/// \brief HoleFilling: unknown cells inside an observed surface (far, sparse camera rays;
/// sensor stripes) bridged from the known cells on both sides, before normals are computed.

#include <predmap/grid/grid_layer.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace predmap {

/// Bridges short gaps of unknown cells between measured cells of one surface.
///
/// A depth camera's rays spread with range: beyond 2-3 m a 2 cm grid gets rows and columns
/// of cells that no ray hits, and every 3x3 window that holds one has no normal, so the far
/// floor breaks into speckle. For each unknown cell, along each grid axis the nearest known
/// cell on either side is looked up within max_gap cells; where both sides are known and
/// their heights differ by at most max_step (one surface, not a floor cell and an object's
/// top), the cell gets the linear interpolation between them. The axis with the shorter
/// span wins; equal spans are averaged. Only measured cells are used, so a filled cell
/// never props up another. Cells outside the data (the view's border, shadows wider than
/// max_gap) stay unknown: it bridges, never extrapolates. O(cells), no allocation after
/// the first call.
class HoleFilling {
public:
  using Ptr = std::shared_ptr<HoleFilling>;
  using ConstPtr = std::shared_ptr<const HoleFilling>;

  struct Parameters {
    int max_gap = 3;         ///< longest run of unknown cells bridged (cells, 0 = off)
    float max_step = 0.03f;  ///< largest height difference across a bridged gap, m
  };

  HoleFilling() = default;
  explicit HoleFilling(const Parameters& p) { setParameters(p); }
  /// Throws predmap::Error for max_gap outside [0, 64] or a negative or non-finite max_step.
  void setParameters(const Parameters& p);
  const Parameters& parameters() const { return params_; }

  /// Fills grid's bridgeable unknown cells in place; returns how many were filled.
  std::size_t fill(HeightGrid& grid);

private:
  Parameters params_;
  std::vector<std::uint8_t> span_;  // per cell, the span of the bridge that filled it (0: none)
  std::vector<int> last_row_;       // per column, its last measured row in the column pass
  std::vector<std::uint8_t> known_, ends_;  // one row's measured cells and bridge ends
};

}  // namespace predmap
