#pragma once
/// \file segment.h
/// \brief Segment and SegmentationResult: what PlanarSegmentation produces.

#include <predmap/grid/grid_layer.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace predmap {

/// One connected region of the height grid.
struct Segment {
  std::uint32_t id = 0;                ///< its value in the label layer (>= 1)
  CellClass cls = CellClass::Unknown;  ///< Planar or NonPlanar
  std::uint32_t cell_count = 0;
  float area = 0.f;                                    ///< m^2
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< mean cell centre and height
  Position min = Position::Zero();  ///< bounding box of the cell centres, map frame
  Position max = Position::Zero();
  Index min_cell = Index::Zero();  ///< bounding box in cells (inclusive)
  Index max_cell = Index::Zero();
  /// Least-squares plane of the cells, n.p + d = 0 with |n| = 1 and n.z >= 0 (for
  /// non-planar segments too, as a summary); NaN if fewer than 3 cells.
  Eigen::Vector4f plane = Eigen::Vector4f::Constant(NAN);
  /// Standard deviation of the cells' distances to that plane, metres.
  float deviation = 0.f;
  /// The segment's cells are cells[first_cell, first_cell + cell_count) of the result.
  std::uint32_t first_cell = 0;
};

/// Segmentation of one grid. The storage is reused from call to call.
struct SegmentationResult {
  LabelGrid labels;               ///< segment id per cell, 0 = none (unknown cell)
  ClassGrid classes;              ///< Unknown / Planar / NonPlanar per cell
  std::vector<Segment> segments;  ///< segments[k].id == k + 1
  /// Cell offsets (row * cols + col), grouped by segment; within a segment in no order to
  /// rely on (mostly the order its region grew, so the row changes from cell to cell).
  std::vector<std::uint32_t> cells;

  const std::uint32_t* cellsBegin(const Segment& s) const { return cells.data() + s.first_cell; }
  const std::uint32_t* cellsEnd(const Segment& s) const {
    return cells.data() + s.first_cell + s.cell_count;
  }
  /// The supporting surface: the planar segment with the most cells (nullptr if none).
  const Segment* largestPlanar() const {
    const Segment* best = nullptr;
    for (const Segment& s : segments)
      if (s.cls == CellClass::Planar && (!best || s.cell_count > best->cell_count)) best = &s;
    return best;
  }
};

}  // namespace predmap
