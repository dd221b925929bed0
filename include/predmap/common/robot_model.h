#pragma once
/// \file robot_model.h
/// \brief RobotModel: the walking robot the maps are queried for and the plans are made
/// for, in one place: the planner, the foothold tests and the
/// simulator's execution check all read it.

namespace predmap {

/// A biped's feet and stepping limits. Defaults for a REEM-C-sized humanoid (about 1.65 m,
/// 80 kg; PAL Robotics' data and the paper's experiments): a 0.21 x 0.13 m sole, feet 0.2 m
/// apart, steps up to 0.3 m long and 0.15 m high, 0.8 s per step.
struct RobotModel {
  float foot_length = 0.21f;     ///< sole length, along the foot's yaw, m
  float foot_width = 0.13f;      ///< sole width, m
  float stance_width = 0.2f;     ///< lateral distance between the feet's centres, m
  float max_step_length = 0.3f;  ///< longest forward step of the swing foot, m
  /// Largest height change of a step, and the swing's clearance over what it passes, m.
  float max_step_height = 0.15f;
  double step_duration = 0.8;  ///< s per step (empirical, as in the paper)
};

}  // namespace predmap
