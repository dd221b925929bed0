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
