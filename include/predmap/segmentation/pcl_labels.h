#pragma once
/// \file pcl_labels.h
/// \brief A SegmentationResult in PCL's forms (target predmap::pcl; the segmentation itself
/// is in predmap::core and needs no PCL).

#include <predmap/segmentation/segment.h>

#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <vector>

namespace predmap {

/// The result over the organized grid cloud (width = cols): a label per point (0 = none)
/// and the point indices of each segment, as pcl::OrganizedMultiPlaneSegmentation returns
/// them.
void toPcl(const SegmentationResult& result, pcl::PointCloud<pcl::Label>& labels,
           std::vector<pcl::PointIndices>& indices);

}  // namespace predmap
