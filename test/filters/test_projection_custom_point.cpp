// A custom point type, compiled through PCL_NO_PRECOMPILE: the template bodies come from
// the header instead of the library's explicit instantiations.
#define PCL_NO_PRECOMPILE
#include <predmap/filters/height_grid_projection.h>

#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <gtest/gtest.h>

struct EIGEN_ALIGN16 StampedPoint {
  PCL_ADD_POINT4D;
  float confidence;
  std::uint32_t stamp;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};
POINT_CLOUD_REGISTER_POINT_STRUCT(StampedPoint, (float, x, x)(float, y, y)(float, z, z)(
                                                    float, confidence, confidence)(
                                                    std::uint32_t, stamp, stamp))

TEST(HeightGridProjection, CustomPointTypeThroughNoPrecompile) {
  auto cloud = std::make_shared<pcl::PointCloud<StampedPoint>>();
  StampedPoint p;
  p.x = 0.25f;
  p.y = 0.75f;
  p.z = 0.4f;
  cloud->push_back(p);
  p.z = 0.9f;
  cloud->push_back(p);
  predmap::HeightGridProjection<StampedPoint> proj;
  proj.setInputCloud(cloud);
  proj.setGridGeometry(predmap::GridGeometry(predmap::Position(0, 0), 0.5f, 2, 2));
  predmap::HeightGrid grid;
  proj.filter(grid);
  EXPECT_EQ(grid(1, 0), 0.9f);
  EXPECT_EQ(grid.countKnown(), 1u);
}
