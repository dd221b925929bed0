#pragma once
/// \file step_validator.h
/// \brief StepValidator: whether one footstep can be taken, each check in the map of the
/// time the step happens (the planner's successor test).
#include <predmap/common/robot_model.h>
#include <predmap/planning/footstep.h>
#include <predmap/prediction/prediction_map_set.h>

#include <cstdint>
#include <vector>

namespace predmap {

/// Tests a step of the swing foot from swing_from, past the stance foot, to a landing:
/// - foothold: the sole on one planar segment, edge_margin from its edges, not covered by
///   a dynamic object (checkFoothold), within max_step_height of the stance foot's height;
///   a cheap test of the centre cell and the four corners rejects most candidates first;
/// - stand: no predicted dynamic object reaches the sole's cells while it stands, until
///   the other foot has swung (the occupancy bits of the maps bracketing that interval);
/// - swing: every cell of the hull the sole (grown by edge_margin, as the map knows
///   outlines only to a cell) sweeps is at most max_step_height above the highest of the
///   three feet, and no predicted dynamic object covers it in the maps bracketing the swing.
/// In static mode every test uses the current map (the baseline that ignores prediction).
///
/// A foot that lifts from where the robot stands now (Lift::Standing: one of the feet a
/// plan starts from) is swept, when the full growth meets something, from its sole grown
/// by half a cell (the cells it touches), and the heights the map shows in those cells do
/// not count: the robot stands there, whatever newer maps say of that margin or of those
/// cells (a post seen a cell nearer once the foot has landed), and a foot that could never
/// lift again would hold the robot there for good. Predicted objects there still count
/// (they are what will come, not what is). The rest of the sweep, every landing and every
/// lift from a planned landing keep the full growth.
///
/// prepare() builds summed-area tables of the tall and the occupied cells, so that most
/// stand and swing tests are answered by a box count; its storage is kept between sets.
class StepValidator {
public:
  /// For the set maps (kept by reference until the next prepare). edge_margin (>= 0) is
  /// the footholds' distance from segment edges, at most the set's inflation radius (where
  /// edge distances are capped), and the growth of the swept sole.
  void prepare(const PredictionMapSet& maps, const RobotModel& robot, float edge_margin,
               bool predict);

  /// The map time a step at time t is checked in: t, or the set's stamp in static mode.
  double mapTime(double t) const { return predict_ ? t : maps_->stamp(); }

  /// Where a swing foot lifts from: a planned landing, or where the robot stands now.
  enum class Lift { Planned, Standing };

  /// The step lifting the swing foot from swing_from at t_lift and landing it at landing
  /// (x, y, yaw) at t_land, while stance stands. On true, landing.z is its foothold height.
  bool accept(const Footstep& stance, const Footstep& swing_from, Footstep& landing, double t_lift,
              double t_land, Lift lift = Lift::Planned) const;

  /// Whether the steps [first, last) (landing order) can be taken one after another from
  /// the feet left and right, each with the latest foot of the other side standing, landed
  /// shift seconds later than its own time and checked in the map of that time (lifting one
  /// step duration before). On true, out (if not null) receives the steps with their
  /// foothold heights and new times. lift: where left and right are (Lift::Standing: the
  /// first step of each side lifts from where the robot stands).
  bool walkHolds(Footstep left, Footstep right, const Footstep* first, const Footstep* last,
                 double shift, std::vector<Footstep>* out, Lift lift = Lift::Planned) const;

  /// The swing part alone: the sole's sweep from from to to clears everything (stance_z:
  /// the standing foot's height).
  bool swingClear(const Footstep& from, const Footstep& to, float stance_z, double t_lift,
                  double t_land, Lift lift = Lift::Planned) const;
  /// The stand part alone: no predicted object reaches the sole of foot during [t_land, t_lift].
  bool standClear(const Footstep& foot, double t_land, double t_lift) const;

private:
  // A summed-area table over the map, (rows + 1) x (cols + 1), for O(1) "is there anything
  // in this box" tests.
  struct AreaCount {
    std::vector<int> sum;
    int cols = 0;
    /// From one flag per cell (row-major, the grid's size).
    void build(const GridGeometry& g, const std::vector<std::uint8_t>& flags);
    int count(int r0, int c0, int r1, int c1) const;  // inclusive, clipped by the caller
    bool any(const GridGeometry& g, const Position& lo,
             const Position& hi) const;  // in a metric box
  };
  bool cornersFit(const Footstep& landing, const PredictionMapSet::CellState& centre,
                  double t) const;
  /// Whether the hull of the sole at from grown by from_grow and at to grown by to_grow
  /// holds no cell above top and none that mask's maps predict an object in (standing:
  /// no cell above top counts whose centre the grown sole at from covers).
  bool sweepClear(const Footstep& from, float from_grow, const Footstep& to, float to_grow,
                  float top, std::uint64_t mask, bool standing) const;

  const PredictionMapSet* maps_ = nullptr;
  RobotModel robot_;
  float edge_margin_ = 0.f;  // the swing's growth
  float margin_ = 0.f;       // the footholds': edge_margin_, capped at the inflation radius
  bool predict_ = true;
  AreaCount tall_;      // cells higher than the lowest one plus max_step_height
  AreaCount occupied_;  // cells a predicted object covers in some map (static: in the current one)
  std::vector<std::uint8_t> flags_;  // prepare()'s scratch, its storage kept
};

}  // namespace predmap
