// TrackingScorer, the evaluations' MOTA: hits, misses, false positives, identity switches,
// and detections of objects out of sight (the map's memory), which count as neither.
#include <gtest/gtest.h>

#include "eval/tracking_score.h"

using namespace predmap;

namespace {

const GridGeometry kGrid(Position(0.f, 0.f), 0.02f, 40, 40);

// A detection of the rows x cols cells with its lowest corner at (r0, c0).
Object detection(int r0, int c0, int rows, int cols) {
  Object o;
  o.cell = Index(r0, c0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) o.cells.push_back({r, c, 0.2f});
  return o;
}

// The truth: object 1 (label 1) at rows and columns 5-14, object 2 at 25-34.
LabelGrid truth() {
  LabelGrid t(kGrid, 0u);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 10; ++c) t.data()(5 + r, 5 + c) = 1u, t.data()(25 + r, 25 + c) = 2u;
  return t;
}

TEST(TrackingScore, ADetectionOfAnObjectOutOfSightIsNeitherAHitNorAFalsePositive) {
  predmap_eval::TrackingScorer scorer(20);
  scorer.setStill({1, 1});
  // Object 1 is seen; object 2 is out of view (3 cells), but the map still holds it.
  const std::vector<Object> objects = {detection(5, 5, 10, 10), detection(25, 25, 10, 10)};
  const std::vector<char> moving = {0, 1};
  scorer.frame(truth(), {100, 3}, objects, {7, 8}, &moving);
  const predmap_eval::TrackingScore& s = scorer.score();
  EXPECT_EQ(s.gt, 1);
  EXPECT_EQ(s.misses, 0);
  EXPECT_EQ(s.false_positives, 0);
  EXPECT_EQ(s.unseen, 1);
  // A remembered standing object whose track moves still sweeps the maps: it counts.
  EXPECT_EQ(s.still, 2);
  EXPECT_EQ(s.still_moving, 1);
  EXPECT_DOUBLE_EQ(s.mota(), 1.0);
}

TEST(TrackingScore, ASecondDetectionOfASeenObjectAndOneOnTheFloorAreFalsePositives) {
  predmap_eval::TrackingScorer scorer(20);
  // Object 1 in two pieces (the larger is the hit), a patch of floor, object 2 missed.
  const std::vector<Object> objects = {detection(5, 5, 10, 6), detection(5, 11, 10, 4),
                                       detection(18, 18, 4, 4)};
  scorer.frame(truth(), {100, 100}, objects, {1, 2, 3});
  const predmap_eval::TrackingScore& s = scorer.score();
  EXPECT_EQ(s.gt, 2);
  EXPECT_EQ(s.misses, 1);
  EXPECT_EQ(s.false_positives, 2);
  EXPECT_EQ(s.unseen, 0);
  EXPECT_DOUBLE_EQ(s.mota(), 1.0 - 3.0 / 2.0);
  // The same object under another track id next frame is an identity switch.
  scorer.frame(truth(), {100, 0}, {detection(5, 5, 10, 10)}, {4});
  EXPECT_EQ(scorer.score().switches, 1);
}

}  // namespace
