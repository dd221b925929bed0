#pragma once
/// \file grid_cloud.h
/// \brief Adapters between height grids and organized PCL clouds.
///
/// The organized form has width = cols and height = rows; point (r, c) holds the centre of
/// cell (r, c) in x and y and the cell's height in z (NaN for unknown cells, which PCL then
/// treats as an invalid point). PCL tools and viewers can show it directly.

#include <predmap/grid/grid_layer.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace predmap {

/// Writes grid into cloud as an organized rows x cols cloud (is_dense = false).
void toPointCloud(const HeightGrid& grid, pcl::PointCloud<pcl::PointXYZ>& cloud);

/// Reads an organized grid cloud laid out on a known geometry. Throws predmap::Error if the
/// cloud's width/height do not match the geometry's cols/rows.
HeightGrid fromPointCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                          const GridGeometry& geometry);

/// Reads an organized grid cloud and infers its geometry from the cell centres. Throws
/// predmap::Error if the cloud's width x height is not its size, a single cell (resolution cannot
/// be inferred), or its x/y values are not the centres of a regular grid.
HeightGrid fromPointCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud);

}  // namespace predmap
