#include <predmap/sim/static_map.h>

namespace predmap {
namespace sim {

Scene staticPart(const Scene& scene) {
  Scene s;
  s.floor = scene.floor;
  for (const Primitive& p : scene.objects)
    if (p.motion.type == Motion::Type::Static) s.objects.push_back(p);
  return s;
}

GlobalMap buildStaticMap(const Scene& scene, const std::vector<Eigen::Isometry3f>& camera_poses,
                         double resolution, const DepthCamera& camera) {
  const Scene still = staticPart(scene);
  GlobalMap map(resolution);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const Eigen::Isometry3f& pose : camera_poses) {
    camera.render(still, pose, cloud);
    map.insertCloud(cloud, pose, camera.intrinsics().max_range + 0.5);
  }
  return map;
}

}  // namespace sim
}  // namespace predmap
