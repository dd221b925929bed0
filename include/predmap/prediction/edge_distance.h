#pragma once
/// \file edge_distance.h
/// \brief EdgeDistance: per cell, the Euclidean distance to the nearest seed cell (an edge
/// between segments, or a predicted footprint), capped at a radius.
#include <predmap/grid/grid_layer.h>

#include <cstdint>
#include <vector>

namespace predmap {

/// A capped Euclidean distance transform over a window of cells.
///
/// Exact for every distance up to the cap: a vertical pass gives each cell its distance to
/// the nearest seed in its column (capped at cap + 1 cells), then a horizontal pass takes
/// the minimum of o^2 + v(c + o)^2 over the offsets |o| <= cap. Both passes stream whole
/// rows, so they vectorize; with the prediction maps' small caps (a few to a few tens of
/// cells) this beats an uncapped O(n) transform (Felzenszwalb's lower envelope), whose
/// inner loop is serial.
class EdgeDistance {
public:
  /// The edge cells of a label layer: 1 where a 4-neighbour inside the grid has a different
  /// label (both sides of a boundary are edge cells, so a foot next to an edge is at
  /// distance 0 from it). Unknown cells (label 0) are segments of their own.
  static void edges(const LabelGrid& labels, MaskGrid& edges);

  /// Distances in cells (not metres) from each cell of a rows x cols window (row-major,
  /// seeds != 0) to the nearest seed, capped at cap_cells (cells farther away get
  /// cap_cells). out has rows * cols values. Throws predmap::Error for a negative cap.
  void compute(const std::uint8_t* seeds, int rows, int cols, int cap_cells, float* out);

  /// Largest cap of compute(labels, radius, out), in cells: the work is O(cap) per cell.
  static constexpr int kMaxCapCells = 4096;
  /// Distance in metres to the nearest edge of labels, capped at radius (metres). Throws
  /// predmap::Error if the radius spans more than kMaxCapCells cells.
  void compute(const LabelGrid& labels, float radius, DistanceGrid& out);

private:
  /// compute() with every distance multiplied by scale and capped at limit.
  void computeScaled(const std::uint8_t* seeds, int rows, int cols, int cap_cells, float scale,
                     float limit, float* out);
  std::vector<std::uint8_t> v8_;  // vertical distance in cells, per cell (caps <= 180)
  std::vector<float> vsq_;        // the same for larger caps, in floats
  std::vector<float> padded_;     // one row of vsq_ with cap cells of +inf on both sides
  std::vector<std::uint16_t> padded16_, best16_;  // the same in integers, for caps <= 180
  MaskGrid edges_;
};

}  // namespace predmap
