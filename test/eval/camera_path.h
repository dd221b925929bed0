#pragma once
// The two inputs of the evaluation programs, behind one interface: a scenario's frame as
// the simulator's true top view, or as the simulated head camera sees it (640 x 480 Xtion,
// structured-light noise, a new noise seed per frame) run through the Pipeline from the
// cloud, with the online global map the Pipeline keeps by default.
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/scenarios.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace predmap_eval {

enum class InputPath { TopView, Camera };

inline const char* pathName(InputPath p) { return p == InputPath::TopView ? "top view" : "camera"; }

/// Feeds one scenario to a Pipeline frame by frame along one input path.
class ScenarioRun {
public:
  /// noise: sigma = noise z^2 on the camera path (the bundled samples use 0.002).
  ScenarioRun(const predmap::sim::Scenario& sc, InputPath path, float noise = 0.002f,
              const predmap::PipelineConfig& base = predmap::PipelineConfig())
      : sc_(sc),
        sim_(sc.scene),
        path_(path),
        noise_(noise),
        pipeline_(withGrid(base, sc.grid)),
        camera_pose_(sc.camera_pose) {}

  /// The camera's pose for the next steps (the scenario's by default): a head camera that
  /// walks with the robot.
  void setCameraPose(const Eigen::Isometry3f& pose) { camera_pose_ = pose; }

  /// Runs the frame at stamp t; afterwards truth() is the true top view at t (on the grid
  /// the cycle ran on: with config.follow, the pipeline's grid moves with the camera) and
  /// visibleCells()[i] the number of grid cells in which object i is seen on this path.
  predmap::PredictionMapSet::ConstPtr step(double t, std::uint32_t seed) {
    const predmap::sim::Scene scene = sim_.sceneAt(t);
    visible_.assign(sc_.scene.objects.size(), 0);
    if (path_ == InputPath::TopView) {
      if (pipeline_.config().follow.enabled) {  // as the cloud path follows the camera
        const Eigen::Vector3f axis = camera_pose_.linear().col(2);
        pipeline_.follow(camera_pose_.translation().head<2>(), std::atan2(axis.y(), axis.x()));
      }
      truth_ = predmap::sim::renderTopView(scene, pipeline_.grid());
      for (std::uint32_t l : truth_.labels.data().reshaped())
        if (l) ++visible_[l - 1];
      return pipeline_.update(truth_.heights, t);
    }
    predmap::sim::DepthNoise n;
    n.sigma_quadratic = noise_;
    n.seed = seed;
    camera_.setNoise(n);
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    camera_.render(scene, camera_pose_, *cloud, &hits_);
    predmap::PredictionMapSet::ConstPtr maps =
        pipeline_.update<pcl::PointXYZ>(cloud, camera_pose_, t);
    truth_ = predmap::sim::renderTopView(scene, pipeline_.grid());
    countVisibleCells(*cloud);
    return maps;
  }

  predmap::Pipeline& pipeline() { return pipeline_; }
  const predmap::Pipeline& pipeline() const { return pipeline_; }
  const predmap::sim::TopView& truth() const { return truth_; }
  const std::vector<int>& visibleCells() const { return visible_; }
  const predmap::sim::Simulation& simulation() const { return sim_; }

private:
  static predmap::PipelineConfig withGrid(predmap::PipelineConfig c,
                                          const predmap::GridGeometry& g) {
    c.grid = g;
    return c;
  }

  // Distinct grid cells per object that a pixel of that object falls in.
  void countVisibleCells(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
    const predmap::GridGeometry& g = pipeline_.grid();
    const std::size_t cells = static_cast<std::size_t>(g.rows()) * g.cols();
    seen_.assign(cells * visible_.size(), 0);
    for (std::size_t p = 0; p < cloud.size(); ++p) {
      const int id = hits_[p];
      if (id <= 0) continue;
      const Eigen::Vector3f q = camera_pose_ * cloud[p].getVector3fMap();
      predmap::Index i;
      if (!q.allFinite() || !g.index(q.head<2>(), i)) continue;
      char& s = seen_[(id - 1) * cells + g.offset(i)];
      if (!s) s = 1, ++visible_[id - 1];
    }
  }

  const predmap::sim::Scenario sc_;  // a copy: the run may outlive the caller's
  predmap::sim::Simulation sim_;
  InputPath path_;
  float noise_;
  predmap::Pipeline pipeline_;
  Eigen::Isometry3f camera_pose_;
  predmap::sim::DepthCamera camera_;
  predmap::sim::TopView truth_;
  std::vector<int> visible_, hits_;
  std::vector<char> seen_;
};

}  // namespace predmap_eval
