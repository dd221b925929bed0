#pragma once
// Simulated moving objects on a real background (issue 13 item 5): the three levelled
// frames of ../shared/data/real/pcl_grabber_sequence (a hand-held OpenNI camera over a
// still carpet with a box, a laptop and a thin object) are the static scene, taken in turn
// at 30 fps; the simulator's objects are ray cast with the recording's intrinsics from the
// same (levelled) camera pose into each depth image, where they are nearer than what the
// camera saw (correct occlusion both ways), with Kinect depth noise. The ground truth of the
// simulated objects comes from the simulator; the real objects are known from the
// background alone (realObjects()).
#include <predmap/common/error.h>
#include <predmap/io/pcd_file.h>
#include <predmap/mapping/level_pose.h>
#include <predmap/pipeline/pipeline.h>
#include <predmap/sim/depth_camera.h>
#include <predmap/sim/simulation.h>
#include <predmap/sim/top_view.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace predmap_eval {

/// The depth block of an OpenNI intrinsics.xml (focal lengths, principal point).
inline predmap::sim::CameraIntrinsics readIntrinsics(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::size_t depth = s.find("<depth>");
  if (!in || depth == std::string::npos)
    throw predmap::Error("readIntrinsics: no <depth> block in " + path);
  predmap::sim::CameraIntrinsics k;
  k.max_range = 10.f;  // the recording's own range: anything the objects are nearer than
  auto field = [&](const char* name) {
    const std::string open = std::string("<") + name + ">";
    const std::size_t at = s.find(open, depth);
    float value = 0.f;
    if (at == std::string::npos || !(std::istringstream(s.substr(at + open.size(), 32)) >> value) ||
        !std::isfinite(value))
      throw predmap::Error(std::string("readIntrinsics: no ") + name + " in " + path);
    return value;
  };
  k.fx = field("focal_length_x");
  k.fy = field("focal_length_y");
  k.cx = field("principal_point_x");
  k.cy = field("principal_point_y");
  return k;
}

class RealBackgroundRun {
public:
  /// dir: the real-data folder; objects: the simulated scene (its floor is the carpet, z = 0
  /// of the levelled frame).
  RealBackgroundRun(const std::string& dir, const predmap::sim::Scene& objects)
      : sim_(objects), camera_(readIntrinsics(dir + "/pcl_grabber_sequence/intrinsics.xml")) {
    predmap::LevelPoseSmoother level;
    for (const char* name : {"frame_20121214T142255.814212.pcd", "frame_20121214T142256.068683.pcd",
                             "frame_20121214T142256.332395.pcd"}) {
      auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
      predmap::loadPcd(dir + "/pcl_grabber_sequence/" + name, *cloud);
      pose_ = level.update(predmap::estimateLevelPose(*cloud));  // held: the camera shakes only
      background_.push_back(cloud);
    }
    findRealObjects();
    predmap::sim::DepthNoise n;
    n.sigma_quadratic = 0.0029f;  // a Kinect's, as in the recording
    noise_ = n;
  }

  /// Frame k at stamp t: background frame k mod 3 with the simulated objects at t.
  void step(int k, double t) {
    const predmap::sim::Scene scene = sim_.sceneAt(t);
    predmap::sim::Scene objects = scene;
    objects.floor = false;  // the carpet is the recording's
    noise_.seed = static_cast<std::uint32_t>(k + 1);
    camera_.setNoise(noise_);
    pcl::PointCloud<pcl::PointXYZ> rendered;
    camera_.render(objects, pose_, rendered, &hits_);
    const pcl::PointCloud<pcl::PointXYZ>& real = *background_[static_cast<std::size_t>(k) % 3];
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(real);
    visible_.assign(scene.objects.size(), 0);
    seen_.assign(scene.objects.size() * grid().size(), 0);
    for (std::size_t p = 0; p < cloud->size(); ++p) {
      if (hits_[p] <= 0 || !std::isfinite(rendered[p].z)) continue;
      if (std::isfinite(real[p].z) && real[p].z <= rendered[p].z) continue;  // seen in front
      (*cloud)[p] = rendered[p];
      countVisible(hits_[p] - 1, rendered[p]);
    }
    pipeline_.update<pcl::PointXYZ>(cloud, pose_, t);
    truth_ = predmap::sim::renderTopView(scene, pipeline_.grid());
  }

  /// Whether a detection is one of the recording's own objects (most of its cells on the
  /// cells the background alone gives objects, grown by two cells).
  bool isRealObject(const predmap::Object& o) const {
    std::size_t on = 0;
    const predmap::GridGeometry& g = grid();
    for (const predmap::Object::Cell& c : o.cells) {
      const predmap::Index i(o.cell.row + c.dr, o.cell.col + c.dc);
      on += g.contains(i) && real_objects_[g.offset(i)];
    }
    return 2 * on > o.cells.size();
  }

  predmap::Pipeline& pipeline() { return pipeline_; }
  const predmap::sim::TopView& truth() const { return truth_; }
  const std::vector<int>& visibleCells() const { return visible_; }
  const predmap::sim::Simulation& simulation() const { return sim_; }
  const predmap::GridGeometry& grid() const { return pipeline_.grid(); }

private:
  // The recording's objects: the cells of what the Pipeline detects on the background
  // frames alone, grown by two cells (the camera shakes by a centimetre per frame).
  void findRealObjects() {
    predmap::Pipeline alone;
    const predmap::GridGeometry& g = alone.grid();
    real_objects_.assign(g.size(), 0);
    for (std::size_t k = 0; k < background_.size(); ++k) {
      alone.update<pcl::PointXYZ>(background_[k], pose_, k / 30.0);
      for (const predmap::Object& o : alone.objects())
        for (const predmap::Object::Cell& c : o.cells)
          for (int dr = -2; dr <= 2; ++dr)
            for (int dc = -2; dc <= 2; ++dc) {
              const predmap::Index i(o.cell.row + c.dr + dr, o.cell.col + c.dc + dc);
              if (g.contains(i)) real_objects_[g.offset(i)] = 1;
            }
    }
  }

  void countVisible(int id, const pcl::PointXYZ& p) {
    const Eigen::Vector3f q = pose_ * p.getVector3fMap();
    predmap::Index i;
    if (!grid().index(q.head<2>(), i)) return;
    char& s = seen_[static_cast<std::size_t>(id) * grid().size() + grid().offset(i)];
    if (!s) s = 1, ++visible_[static_cast<std::size_t>(id)];
  }

  predmap::sim::Simulation sim_;
  predmap::sim::DepthCamera camera_;
  predmap::sim::DepthNoise noise_;
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> background_;
  Eigen::Isometry3f pose_ = Eigen::Isometry3f::Identity();
  predmap::Pipeline pipeline_;
  predmap::sim::TopView truth_;
  std::vector<int> hits_, visible_;
  std::vector<char> seen_, real_objects_;
};

}  // namespace predmap_eval
