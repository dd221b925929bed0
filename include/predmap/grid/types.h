#pragma once
/// \file types.h
/// \brief The grid module's basic names, defined once: Index, Position, Length and Layer.

#include <Eigen/Core>
#include <cstdint>

namespace predmap {

/// A cell index: (row, col). Rows run along the map's y axis, columns along its x axis.
using Index = Eigen::Array2i;
/// A position in the map frame, metres.
using Position = Eigen::Vector2f;
/// A 2D extent (x, y), metres.
using Length = Eigen::Vector2f;

/// Contiguous row-major storage of one value per cell. Cell (r, c) is at data()[r * cols + c],
/// so whole layers can be used in Eigen expressions and rows can be streamed by hot loops.
template <typename T>
using Layer = Eigen::Array<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Per-cell surface class, shared by the segmentation and prediction stages.
enum class CellClass : std::uint8_t { Unknown = 0, Planar = 1, NonPlanar = 2 };

}  // namespace predmap
