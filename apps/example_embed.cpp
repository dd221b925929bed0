// example_embed: predmap inside your own PCL code, in three ways (docs/architecture.md).
// 1. The filters on their own, PCL style: setInputCloud, then filter.
// 2. The whole cycle through Pipeline, and a planner thread reading the snapshots.
// 3. Queries a footstep planner makes on a snapshot.
// Usage: example_embed CLOUD.pcd   (a PCD whose VIEWPOINT is the sensor pose, e.g. pcd/fig5)
#include <predmap/filters/height_grid_projection.h>
#include <predmap/filters/median_filter_3x3.h>
#include <predmap/io/pcd_file.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/planning/foothold.h>

#include <iostream>
#include <thread>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " CLOUD.pcd\n";
    return 2;
  }
  try {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    predmap::loadPcd(argv[1], *cloud);
    const Eigen::Isometry3f pose = predmap::viewpointPose(*cloud);  // the sensor in the map frame

    // 1. A filter, as in any PCL pipeline.
    predmap::HeightGridProjection<pcl::PointXYZ> projection;
    projection.setInputCloud(cloud);
    projection.setSensorPose(pose);
    projection.setGridGeometry(
        predmap::GridGeometry(predmap::Position(0.5f, -2.f), 0.02f, 200, 200));
    predmap::HeightGrid grid;
    projection.filter(grid);
    predmap::MedianFilter3x3().filter(grid, grid);
    std::cout << "projection: " << grid.countKnown() << " of " << grid.size() << " cells known\n";

    // 2. The whole cycle. A planner thread takes the latest snapshot whenever it likes:
    //    snapshots are immutable, and the next cycle builds into another one.
    predmap::PipelineConfig config;  // defaults for every stage
    predmap::Pipeline pipeline(config);
    std::thread planner([&pipeline] {
      for (int i = 0; i < 100 && !pipeline.latest(); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
    predmap::PredictionMapSet::ConstPtr maps;
    for (int frame = 0; frame < 3; ++frame)
      maps = pipeline.update<pcl::PointXYZ>(cloud, pose, frame / 30.0);
    planner.join();
    const predmap::StageTimes& t = pipeline.timings();
    std::cout << "cycle: " << t.total << " ms (segmentation " << t.segmentation << ", prediction "
              << t.prediction << "), " << pipeline.segmentation().segments.size() << " segments, "
              << maps->mapCount() << " maps\n";

    // 3. What a footstep planner asks, at the time it expects to take the step.
    predmap::Sole foot;  // 0.21 x 0.13 m
    foot.centre = predmap::Position(1.2f, 0.f);
    const double when = maps->stamp() + 2.0;
    const auto hold = predmap::checkFoothold(*maps, foot, when, 0.02f);
    std::cout << "foothold at (1.2, 0) in 2 s: " << (hold.ok() ? "yes" : "no") << ", map "
              << hold.map << ", height " << hold.height << " m; free for the next 5 s: "
              << (maps->isFree(foot.centre, maps->stamp(), maps->stamp() + 5.0) ? "yes" : "no")
              << "\n";
  } catch (const std::exception& e) {
    std::cerr << "example_embed: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
