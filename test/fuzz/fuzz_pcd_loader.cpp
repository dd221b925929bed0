// libFuzzer target: arbitrary bytes as a PCD file through predmap's loader (parsePcd is
// what loadPcd runs on the file's bytes), then, when they parse, one Pipeline cycle on the
// cloud at the camera pose the file's VIEWPOINT gives. Only predmap::Error may come out.
#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/io/pcd_reader.h>
#include <predmap/pipeline/pipeline.h>

#include <pcl/conversions.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Small limits keep each run fast; the checks are the same as at the default limits.
  predmap::PcdLimits limits;
  limits.max_cloud_bytes = std::size_t{1} << 22;
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  try {
    predmap::parsePcd(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.pcd", blob,
                      origin, orientation, limits);
  } catch (const predmap::Error&) {
    return 0;
  }
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  pcl::fromPCLPointCloud2(blob, *cloud);
  cloud->sensor_origin_ = origin;
  cloud->sensor_orientation_ = orientation;
  predmap::PipelineConfig config;
  config.grid = predmap::GridGeometry(predmap::Position(-1.f, -1.f), 0.05f, 40, 40);
  predmap::Pipeline pipeline(config);
  try {
    pipeline.update<pcl::PointXYZ>(cloud, predmap::viewpointPose(*cloud), 0.0);
  } catch (const predmap::Error&) {}
  return 0;
}
