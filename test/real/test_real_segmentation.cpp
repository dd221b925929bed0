// Segmentation on real recordings (skipped when ../shared/data/real is absent).
#include "eval/real_background.h"
#include "eval/real_segmentation.h"
#include "eval/tracking_score.h"
#include "test_helpers.h"

#include <predmap/pipeline/pipeline.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <utility>

namespace {

TEST(RealRecordings, MosdTableIsOnePlaneAndObjectsAreSeparate) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  int objects = 0, separated = 0;
  for (int k : {0, 5, 10, 17, 20, 25, 30, 33, 38, 44}) {
    const std::string file = dir + "/mosd_learn/learn" + std::to_string(k) + ".pcd";
    const predmap_eval::MosdScore s = predmap_eval::scoreMosd(file);
    EXPECT_TRUE(s.table_planar) << file;
    EXPECT_GT(s.table_iou, 0.95) << file;
    objects += s.objects;
    separated += s.separated;
  }
  EXPECT_GE(objects, 20);
  EXPECT_EQ(separated, objects);
}

// Floor scenes, on the robot's 2 cm grid: the floor comes out as one planar segment
// holding at least 85% of the cells measured within 1.5 cm of it, and nothing standing on
// it (cells more than 8 cm above it: the box, the bottles, the chair; the flat base of the
// laptop is lower than that) is part of it. 8 cm = the segmentation's 3 cm attach
// tolerance for cells at a shadow's rim plus the sensor's depth noise. Judged within 2.5 m
// of the camera: beyond, a Kinect's depth noise (about 0.0029 z^2 m) grows past 2 cm.
TEST(RealRecordings, FloorScenesKeepObjectsOffTheFloor) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  for (const char* name :
       {"scenes/region_growing_rgb_tutorial.pcd", "scenes/milk_cartoon_all_small_clorox.pcd",
        "pcl_grabber_sequence/frame_20121214T142255.814212.pcd"}) {
    pcl::PointCloud<pcl::PointXYZRGBA> cloud;
    predmap::loadPcd(dir + "/" + name, cloud);
    const predmap_eval::RealSegmentation s = predmap_eval::segmentRecording(cloud, 0.02f);
    ASSERT_NE(s.dominant, 0u) << name;
    const predmap::Segment& floor = s.result.segments[s.dominant - 1];
    EXPECT_EQ(floor.cls, predmap::CellClass::Planar) << name;
    std::size_t floor_cells = 0, near_floor = 0, raised = 0, raised_in_floor = 0;
    for (int i = 0; i < s.heights.data().size(); ++i) {
      const predmap::Index cell(i / s.grid.cols(), i % s.grid.cols());
      if (s.grid.cellCentre(cell).norm() > 2.5f) continue;  // the camera is above the origin
      const float h = s.heights.data().data()[i];
      const bool in_floor = s.result.labels.data().data()[i] == s.dominant;
      floor_cells += in_floor;
      near_floor += std::abs(h) < 0.015f;
      if (h > 0.08f) {
        ++raised;
        raised_in_floor += in_floor;
      }
    }
    EXPECT_GT(floor_cells, near_floor * 85 / 100) << name;
    EXPECT_GT(raised, 50u) << name;
    EXPECT_EQ(raised_in_floor, 0u) << name;
  }
}

// five_people (Kinect, VGA): the floor holds ~13% of the points, a wall more. Levelling
// finds the floor (the largest plane below the camera's horizon), the same pose every time,
// and the default pipeline on that pose sees the people and nothing flat on the floor (the
// Kinect's depth steps used to give ~15 objects 3-5 cm tall). Each of the five people is an
// object of its own (1.5-2 m tall): the two nearest the camera on the left touch through
// their low fringe (the step from it up to each keeps them apart), the two in the middle
// shoulder to shoulder (a saddle 0.5 m below their heads); both pairs used to be one
// object each. No person carries a strip of the far floor (the Kinect's far floor breaks
// into planar strips tilted a few degrees, which used to join the people they touch: a
// person's object was up to 0.9 m^2). The other objects are a person cut by the image's
// edge, bits of wall and a few small things at the grid's far edge.
TEST(RealRecordings, FivePeopleLevelledOnTheFloorWithoutFlatObjects) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>>();
  predmap::loadPcd(dir + "/scenes/five_people.pcd", *cloud);
  const predmap::LevelPose lp = predmap::estimateLevelPose(*cloud);
  const predmap::LevelPose again = predmap::estimateLevelPose(*cloud);
  EXPECT_TRUE(lp.pose.isApprox(again.pose)) << "deterministic";
  EXPECT_GT(lp.pose.translation().z(), 0.5f);
  EXPECT_LT(lp.pose.translation().z(), 2.5f);
  std::size_t finite = 0;
  for (const auto& p : *cloud) finite += std::isfinite(p.z);
  EXPECT_GT(lp.inliers, finite / 10);
  predmap::Pipeline pipeline;
  pipeline.update<pcl::PointXYZRGBA>(cloud, lp.pose, 0.0);
  EXPECT_GE(pipeline.objects().size(), 3u);
  EXPECT_LE(pipeline.objects().size(), 12u);
  int people = 0;
  for (const predmap::Object& o : pipeline.objects()) {
    EXPECT_GE(o.height, 0.05f) << "an object flat on the floor";
    if (o.height < 1.5f || o.height > 2.f) continue;
    ++people;
    EXPECT_LT(o.area, 0.25f) << "a person with a strip of floor";
  }
  EXPECT_EQ(people, 5);
}

}  // namespace

namespace {

// pcl_grabber_sequence: a hand-held camera over a still scene (a box, a laptop, a thin
// object on the carpet), three frames at ~4 fps, levelled as `predmap_process --level`
// does: one held pose (each frame's own levelling jitters by ~0.3 degrees, which moved the
// thin object's centroid by 1 cm more per frame and marked its track dynamic). No track moves.
TEST(RealRecordings, StaticGrabberReplayHasNoMovingTrack) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  const std::pair<const char*, double> frames[] = {{"frame_20121214T142255.814212.pcd", 0.0},
                                                   {"frame_20121214T142256.068683.pcd", 0.254471},
                                                   {"frame_20121214T142256.332395.pcd", 0.518183}};
  predmap::Pipeline pipeline;
  predmap::LevelPoseSmoother level;
  for (const auto& [name, stamp] : frames) {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    predmap::loadPcd(dir + "/pcl_grabber_sequence/" + name, *cloud);
    const Eigen::Isometry3f pose = level.update(predmap::estimateLevelPose(*cloud));
    EXPECT_EQ(level.restarted(), stamp == 0.0) << name << ": the camera did not move";
    pipeline.update<pcl::PointXYZ>(cloud, pose, stamp);
  }
  EXPECT_GE(pipeline.tracker().tracks().size(), 3u);
  for (const predmap::Track& t : pipeline.tracker().tracks())
    EXPECT_FALSE(t.model.dynamic())
        << "track " << t.id << " at " << t.history.back().position.transpose();
}

}  // namespace

namespace {

// Issue 13 item 5: a ball rolls and a box slides on the real carpet of pcl_grabber_sequence
// (eval/real_background.h: ray cast into the recording's depth images with its intrinsics,
// occluded by and occluding the real objects). Both are tracked (MOTA over the simulated
// objects, the recording's own box, laptop and thin object not counted), keep their ids,
// the box's stopping point is predicted while it slides, and the real objects stay still.
TEST(RealRecordings, SimulatedObjectsOnTheGrabberBackground) {
  PREDMAP_REQUIRE_REAL_DATA(dir);
  using predmap::sim::Motion;
  using predmap::sim::Primitive;
  predmap::sim::Scene scene;
  Primitive ball = Primitive::sphere({1.55f, 0.45f, 0.08f}, 0.08f);
  ball.motion = Motion::rolling({-0.4f, 0.f}, 0.02f);  // carpet: stops 0.41 m on, at 2 s
  Primitive box = Primitive::box({0.95f, 0.75f, 0.075f}, {0.2f, 0.2f, 0.15f});
  box.motion = Motion::sliding({0.f, -1.5f}, 0.2f);  // stops 0.57 m on, at 0.77 s
  scene.objects = {ball, box};
  predmap_eval::RealBackgroundRun run(dir, scene);
  const Eigen::Vector2f box_rest = run.simulation().state(1, 30.0).position.head<2>();
  predmap_eval::TrackingScorer scorer(20, std::getenv("PREDMAP_TEST_VERBOSE") != nullptr);
  std::vector<float> stop_errors;
  int real_frames = 0, real_moving = 0;  // the recording's objects, and those marked dynamic
  for (int k = 0; k < 90; ++k) {
    const double t = k / 30.0;
    run.step(k, t);
    const predmap::Pipeline& p = run.pipeline();
    std::vector<predmap::Object> scored;
    std::vector<int> ids;
    for (std::size_t i = 0; i < p.objects().size(); ++i) {
      const predmap::Track& tr = p.tracker().tracks()[p.tracker().objectTracks()[i]];
      if (run.isRealObject(p.objects()[i])) {
        ++real_frames;
        real_moving += tr.model.dynamic();
        continue;
      }
      scored.push_back(p.objects()[i]);
      ids.push_back(tr.id);
    }
    scorer.frame(run.truth().labels, run.visibleCells(), scored, ids);
    // The box's predicted stopping point while it slides (from 0.4 s: 0.25 s in view).
    const Eigen::Vector2f at = run.simulation().state(1, t).position.head<2>();
    if (t < 0.4 || t > 0.75) continue;
    float err = INFINITY;
    for (const predmap::Track& tr : p.tracker().tracks())
      if (tr.unseen == 0 && (tr.history.back().position - at).norm() < 0.15f)
        err = std::min(err, (tr.model.stopPoint() - box_rest).norm());
    stop_errors.push_back(err);
  }
  const predmap_eval::TrackingScore& s = scorer.score();
  std::cout << "simulated objects on the real background: " << s.gt << " object frames, "
            << s.misses << " misses, " << s.false_positives << " false positives, " << s.switches
            << " identity switches, MOTA " << s.mota() << "; box stopping point"
            << " error while sliding (0.4-0.75 s):";
  for (float e : stop_errors) std::cout << " " << e;
  std::cout << " m; the recording's objects marked dynamic in " << real_moving << " of "
            << real_frames << " object frames\n";
  EXPECT_GE(s.gt, 150);  // both seen for most of the 90 frames
  EXPECT_GE(s.mota(), 0.95);
  EXPECT_EQ(s.switches, 0);
  // The recording's box, laptop and thin object stay still too (the online map, fed frames
  // a centimetre apart, grows the laptop's outline over the first 0.7 s).
  EXPECT_LE(real_moving, real_frames / 50);
  ASSERT_FALSE(stop_errors.empty());
  std::sort(stop_errors.begin(), stop_errors.end());
  EXPECT_LE(stop_errors[stop_errors.size() / 2], 0.15f);
}

}  // namespace
