#pragma once
// What the programs make of a frame's pose and coverage: the sensor pose from a PCD's
// VIEWPOINT (levelled where it holds none but the OpenNI grabber's display orientation), and
// what they say about a frame that gives the map little to work with (a VIEWPOINT that is
// no pose, a cloud whose points fall outside the grid or the height band), so that a user
// who gets an empty map is told why instead of guessing.
#include <predmap/grid/grid_layer.h>
#include <predmap/mapping/level_pose.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <utility>

namespace predmap {
class Pipeline;
}

namespace predmap_apps {

/// Why the cloud's VIEWPOINT is no sensor pose, as a phrase ("an identity VIEWPOINT"), or
/// empty when it is one (predmap::hasViewpoint).
std::string missingPoseReason(const pcl::PointCloud<pcl::PointXYZ>& cloud);

/// The sensor poses of a recording's frames as the programs take them by default: a
/// VIEWPOINT that holds a pose as it is; the OpenNI grabber's display VIEWPOINT, and an
/// identity VIEWPOINT on a camera's organized cloud in its optical frame
/// (predmap::opticalFrameIntrinsics), levelled on the floor (a height map seen from the
/// camera's side would be of no use); any other identity VIEWPOINT as it is (its cloud may be
/// in a map frame already). A VIEWPOINT that is no pose is said once, on stderr.
class ViewpointPoses {
public:
  /// prefix: what starts each message ("predmap_plan: "); identity_hint: the options that
  /// give a pose, for the identity VIEWPOINT's warning.
  ViewpointPoses(std::string prefix, std::string identity_hint)
      : prefix_(std::move(prefix)), identity_hint_(std::move(identity_hint)) {}

  /// Throws predmap::Error where a cloud to be levelled has no floor to level on.
  Eigen::Isometry3f pose(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                         const std::filesystem::path& file);
  /// The cloud levelled on its floor, one pose held while the camera stands still on it
  /// (predmap::LevelPoseSmoother); a camera that moved against the floor is said. Throws
  /// predmap::Error where there is no floor.
  Eigen::Isometry3f levelled(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                             const std::filesystem::path& file);
  /// Whether the last pose() or levelled() levelled its cloud.
  bool lastLevelled() const { return last_levelled_; }
  /// Whether the last pose() took its cloud as in the map frame already (no camera pose and
  /// not a camera's own cloud): its points have no rays from the origin to smooth along.
  bool lastInMapFrame() const { return last_in_map_frame_; }

private:
  std::string prefix_, identity_hint_;
  predmap::LevelPoseSmoother level_;
  bool warned_ = false;
  bool last_levelled_ = false;
  bool last_in_map_frame_ = false;
};

/// Where the programs put a levelled recording's grid when --origin is not given. The
/// default grid starts 0.5 m ahead of the camera's foot, where a head camera's view of the
/// floor begins; a low camera, or one looking down at a table, sees nearer. The move (whole
/// columns, toward the camera) that brings the grid's near edge (its least x) to the
/// nearest 1% of the frame's finite points that fall in the grid's rows and the height
/// band [band_min, band_max], where those come nearer than the edge; none otherwise.
predmap::Index nearEdgeMove(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                            const Eigen::Isometry3f& pose, const predmap::GridGeometry& grid,
                            float band_min, float band_max);

/// Places a pipeline's grid by nearEdgeMove on the first frame, if that frame was levelled
/// and --origin was not given (then never again: the grid stays where the user's first
/// frame put it), and says where on stderr.
class FirstFrameGrid {
public:
  FirstFrameGrid(std::string prefix, bool origin_given)
      : prefix_(std::move(prefix)), done_(origin_given) {}
  void place(predmap::Pipeline& pipeline, const pcl::PointCloud<pcl::PointXYZ>& cloud,
             const Eigen::Isometry3f& pose, bool levelled);

private:
  std::string prefix_;
  bool done_;
};

/// Empty unless a frame's projection (raw: the pipeline's heights before filtering) left
/// the grid almost empty although the cloud is a real frame: fewer than 1% of the grid's
/// cells known from at least 1000 finite points. Then the warning: how many cells from how
/// many points, and what to check (pose_options: the options that give the pose).
std::string gridMissedWarning(const predmap::HeightGrid& raw,
                              const pcl::PointCloud<pcl::PointXYZ>& cloud,
                              const std::string& pose_options);

}  // namespace predmap_apps
