#pragma once
// The benchmarks' common input: the fig5 scene seen by the default head camera, rendered
// and projected once per program.
#include <predmap/filters/height_grid_projection.h>
#include <predmap/sim/scenarios.h>

#include <array>

namespace predmap_bench {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The fig5 scene seen by the default head camera: 640x480, fx = fy = 525, 1.65 m high,
// pitched down 45 degrees; rendered once.
inline const predmap::sim::Scenario& scenario() {
  static const predmap::sim::Scenario s = predmap::sim::fig5Scenario();
  return s;
}
inline Cloud::ConstPtr sceneCloud() {
  static const Cloud::ConstPtr cloud = [] {
    auto c = std::make_shared<Cloud>();
    predmap::sim::DepthCamera().render(scenario().scene, scenario().camera_pose, *c);
    return c;
  }();
  return cloud;
}
// The projected 200x200 height grid (with its occlusion shadows) and a copy whose unknown
// cells are filled with the floor, as after shadow filling.
inline const predmap::HeightGrid& sceneGrid(bool filled) {
  static const auto grids = [] {
    predmap::HeightGridProjection<pcl::PointXYZ> proj;
    proj.setInputCloud(sceneCloud());
    proj.setSensorPose(scenario().camera_pose);
    proj.setGridGeometry(scenario().grid);
    std::array<predmap::HeightGrid, 2> g;
    proj.filter(g[0]);
    g[1] = g[0];
    g[1].data() = g[1].data().isNaN().select(0.f, g[1].data());
    return g;
  }();
  return grids[filled ? 1 : 0];
}

}  // namespace predmap_bench
