#pragma once
/// \file foothold.h
/// \brief Foothold tests on a PredictionMapSet: whether a foot's sole can stand at a place
/// at a time, over the set's public cell queries.
#include <predmap/common/robot_model.h>
#include <predmap/grid/oriented_rectangle.h>
#include <predmap/prediction/prediction_map_set.h>

#include <cstdint>

namespace predmap {

/// A foot's sole: centre, yaw (of its length axis from the x axis), length x width; by
/// default the size of RobotModel's foot.
struct Sole : OrientedRectangle {
  Sole() : Sole(Position::Zero(), 0.f) {}
  Sole(const Position& c, float yaw_rad, const RobotModel& robot = RobotModel())
      : Sole(c, yaw_rad, robot.foot_length, robot.foot_width) {}
  Sole(const Position& c, float yaw_rad, float length_m, float width_m)
      : OrientedRectangle{c, yaw_rad, length_m, width_m} {}
};

/// The outcome of a foothold test.
struct FootholdResult {
  /// Ok, then from the most severe to the least.
  enum class Reason { Ok, OutsideMap, Unknown, Dynamic, NotPlanar, MixedSegments, NearEdge };
  Reason reason = Reason::Ok;
  bool ok() const { return reason == Reason::Ok; }
  float height = HeightGrid::kUnknown;  ///< mean height under the sole (if ok)
  std::uint32_t label = 0;              ///< the segment it stands on (if ok)
  int map = 0;                          ///< the map of the time asked about
};

/// Whether the sole is a safe foothold in the map of time t: every cell whose centre lies
/// in it is known, planar, not covered by a dynamic object, of one segment, and at least
/// edge_margin from an edge (a sole smaller than a cell: its centre's cell). The reason is
/// the most severe failure over the cells, in the order of Reason, so it does not depend on
/// the scan order. Throws predmap::Error if edge_margin is negative or above the set's
/// inflation radius (edge distances are capped there, so it could never pass).
FootholdResult checkFoothold(const PredictionMapSet& maps, const Sole& sole, double t,
                             float edge_margin);

inline bool isFoothold(const PredictionMapSet& maps, const Sole& sole, double t,
                       float edge_margin) {
  return checkFoothold(maps, sole, t, edge_margin).ok();
}

}  // namespace predmap
