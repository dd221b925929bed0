#include <predmap/common/error.h>
#include <predmap/filters/grid_cloud.h>
#include <predmap/io/grid_pcd.h>
#include <predmap/io/pcd_file.h>

namespace predmap {

void saveGridPCD(const std::string& path, const HeightGrid& grid) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  toPointCloud(grid, cloud);
  savePcd(path, cloud);
}

void saveLabelledGridPCD(const std::string& path, const HeightGrid& grid, const LabelGrid& labels) {
  if (labels.geometry() != grid.geometry())
    throw Error("saveLabelledGridPCD: '" + path + "': the labels' grid is not the height grid's");
  pcl::PointCloud<pcl::PointXYZ> xyz;
  toPointCloud(grid, xyz);
  pcl::PointCloud<pcl::PointXYZL> cloud;
  cloud.width = xyz.width;
  cloud.height = xyz.height;
  cloud.is_dense = xyz.is_dense;
  cloud.resize(xyz.size());
  const std::uint32_t* l = labels.data().data();
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    cloud[i].x = xyz[i].x, cloud[i].y = xyz[i].y, cloud[i].z = xyz[i].z;
    cloud[i].label = l[i];
  }
  savePcd(path, cloud);
}

HeightGrid loadGridPCD(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  loadPcd(path, cloud);
  try {
    return fromPointCloud(cloud);
  } catch (const Error& e) {
    throw Error("loadGridPCD: '" + path + "': " + e.what());
  }
}

}  // namespace predmap
