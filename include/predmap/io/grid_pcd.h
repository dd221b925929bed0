#pragma once
/// \file grid_pcd.h
/// \brief PCD save and load of height grids, in the organized form of filters/grid_cloud.h.

#include <predmap/grid/grid_layer.h>

#include <string>

namespace predmap {

/// Saves the grid as a binary-compressed organized PCD. Throws predmap::Error on failure.
void saveGridPCD(const std::string& path, const HeightGrid& grid);

/// Loads a grid saved by saveGridPCD (or any organized grid cloud with x, y, z fields).
/// Throws predmap::Error naming the path for a missing, corrupt or non-grid file.
HeightGrid loadGridPCD(const std::string& path);
/// Writes the grid with its segment labels as an organized pcl::PointXYZL cloud (width =
/// cols, row r = grid row r): x, y the cell centre, z the height (NaN unknown), label the
/// segment id (0 = none). Throws predmap::Error if the geometries differ or on failure.
void saveLabelledGridPCD(const std::string& path, const HeightGrid& grid, const LabelGrid& labels);

}  // namespace predmap
