#pragma once
/// \file plan_image.h
/// \brief A footstep plan drawn over the prediction maps (like the paper's Figs. 11, 12).
#include <predmap/common/robot_model.h>
#include <predmap/io/map_images.h>
#include <predmap/planning/footstep.h>

namespace predmap {

/// renderPredictions(set) with the cells under every footstep's sole (robot's foot, yawed)
/// filled: left feet magenta, right feet white; the predicted footprints' colours give the
/// times at which the objects are where, so a foot's step index can be compared with them.
RgbImage renderPlan(const PredictionMapSet& set, const Plan& plan,
                    const RobotModel& robot = RobotModel());

}  // namespace predmap
