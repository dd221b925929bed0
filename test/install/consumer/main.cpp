// An outside project: project three points into a grid through the installed library.
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/median_filter_3x3.h>

#include <iostream>

int main() {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->push_back(pcl::PointXYZ(0.1f, 0.1f, 0.3f));
  cloud->push_back(pcl::PointXYZ(0.1f, 0.1f, 0.5f));
  cloud->push_back(pcl::PointXYZ(0.3f, 0.1f, 0.2f));
  predmap::HeightGridProjection<pcl::PointXYZ> proj;
  proj.setInputCloud(cloud);
  proj.setGridGeometry(predmap::GridGeometry(predmap::Position(0, 0), 0.2f, 2, 2));
  predmap::HeightGrid grid;
  proj.filter(grid);
  predmap::MedianFilter3x3().filter(grid, grid);
  const bool ok = grid.countKnown() == 2 && grid(0, 0) == 0.5f;
  std::cout << (ok ? "consumer ok" : "consumer: wrong grid") << "\n";
  return ok ? 0 : 1;
}
