// A custom point type, compiled through PCL_NO_PRECOMPILE: the template bodies come from
// the headers (impl/*.hpp) instead of the library's explicit instantiations, for every
// point-type template: the projection, the levelling, the global map and the pipeline.
#define PCL_NO_PRECOMPILE
#include <predmap/filters/height_grid_projection.h>
#include <predmap/mapping/global_map.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/pipeline/pipeline.h>

#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <gtest/gtest.h>

#include <cmath>

struct EIGEN_ALIGN16 StampedPoint {
  PCL_ADD_POINT4D;
  float confidence;
  std::uint32_t stamp;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};
POINT_CLOUD_REGISTER_POINT_STRUCT(StampedPoint,
                                  (float, x, x)(float, y, y)(float, z, z)(float, confidence,
                                                                          confidence)(std::uint32_t,
                                                                                      stamp, stamp))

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

namespace {

// A floor at z = 0 seen from 1.5 m up looking along +x and down (optical frame: z forward,
// y down), with a box of points 0.3 m high on it; in the sensor frame.
pcl::PointCloud<StampedPoint>::Ptr floorCloud(Eigen::Isometry3f& sensor_pose) {
  sensor_pose = Eigen::Isometry3f::Identity();
  sensor_pose.translation() = Eigen::Vector3f(0.f, 0.f, 1.5f);
  // Columns of the optical frame in the map frame: x right = -y_map, y down = -z_map
  // tilted, z forward = +x_map tilted down by 40 degrees.
  const float a = 40.f * static_cast<float>(M_PI) / 180.f;
  const Eigen::Vector3f z(std::cos(a), 0.f, -std::sin(a)), x(0.f, -1.f, 0.f);
  sensor_pose.linear().col(0) = x;
  sensor_pose.linear().col(1) = z.cross(x);
  sensor_pose.linear().col(2) = z;
  auto cloud = std::make_shared<pcl::PointCloud<StampedPoint>>();
  const Eigen::Isometry3f to_sensor = sensor_pose.inverse();
  for (float mx = 0.6f; mx < 3.f; mx += 0.02f)
    for (float my = -1.f; my < 1.f; my += 0.02f) {
      const bool box = mx > 1.5f && mx < 1.8f && std::abs(my) < 0.15f;
      const Eigen::Vector3f p = to_sensor * Eigen::Vector3f(mx, my, box ? 0.3f : 0.f);
      StampedPoint q;
      q.x = p.x(), q.y = p.y(), q.z = p.z();
      q.confidence = 1.f;
      q.stamp = 7;
      cloud->push_back(q);
    }
  return cloud;
}

}  // namespace

TEST(LevelPose, CustomPointTypeThroughNoPrecompile) {
  Eigen::Isometry3f truth;
  const auto cloud = floorCloud(truth);
  const predmap::LevelPose level = predmap::estimateLevelPose(*cloud);
  // The levelled frame puts the floor at z = 0 and the sensor 1.5 m above it.
  EXPECT_NEAR(level.pose.translation().z(), 1.5f, 0.01f);
  EXPECT_NEAR((level.pose.linear() * Eigen::Vector3f::UnitZ())
                  .dot(truth.linear() * Eigen::Vector3f::UnitZ()),
              1.f, 1e-3f);
  EXPECT_GT(level.inliers, cloud->size() * 8 / 10);
}

TEST(GlobalMap, CustomPointTypeThroughNoPrecompile) {
  Eigen::Isometry3f pose;
  const auto cloud = floorCloud(pose);
  predmap::GlobalMap map(0.05);
  map.insertCloud(*cloud, pose, 5.0);
  // The box's top is in the map's height raster; the floor around it at 0.
  const predmap::GridGeometry g(predmap::Position(0.6f, -1.f), 0.05f, 48, 40);
  const predmap::HeightGrid& raster = map.heightRaster(g, -0.5f, 2.f);
  predmap::Index box, floor;
  ASSERT_TRUE(g.index(predmap::Position(1.65f, 0.f), box));
  ASSERT_TRUE(g.index(predmap::Position(2.5f, 0.6f), floor));
  EXPECT_NEAR(raster(box), 0.3f, 0.06f);
  EXPECT_NEAR(raster(floor), 0.f, 0.06f);
}

TEST(Pipeline, CustomPointTypeThroughNoPrecompile) {
  Eigen::Isometry3f pose;
  const auto cloud = floorCloud(pose);
  predmap::PipelineConfig config;
  config.grid = predmap::GridGeometry(predmap::Position(0.6f, -1.f), 0.02f, 100, 120);
  predmap::Pipeline pipeline(config);
  const auto set = pipeline.update<StampedPoint>(cloud, pose, 1.0);
  ASSERT_TRUE(set);
  EXPECT_GT(pipeline.heights().countKnown(), config.grid.size() / 2);
}
