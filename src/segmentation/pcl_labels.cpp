#include <predmap/segmentation/pcl_labels.h>

namespace predmap {

void toPcl(const SegmentationResult& result, pcl::PointCloud<pcl::Label>& labels,
           std::vector<pcl::PointIndices>& indices) {
  const GridGeometry& g = result.labels.geometry();
  labels.resize(static_cast<std::size_t>(g.cols()), static_cast<std::size_t>(g.rows()));
  const std::uint32_t* l = result.labels.data().data();
  for (std::size_t i = 0; i < g.size(); ++i) labels[i].label = l[i];
  indices.assign(result.segments.size(), pcl::PointIndices());
  for (std::size_t k = 0; k < result.segments.size(); ++k) {
    const Segment& s = result.segments[k];
    indices[k].indices.assign(result.cellsBegin(s), result.cellsEnd(s));
  }
}

}  // namespace predmap
