#pragma once
// The shipped iCub and its base pose standing on its left sole at the origin, in the home posture: the
// set-up of the plant tests.
#include <Eigen/Geometry>

#include "model/robot_description.hpp"
#include "model/stance.hpp"

namespace telewalk::sim::testing {

struct IcubOnTheGround {
  model::RobotDescription robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  Eigen::Isometry3d X_WB;
  IcubOnTheGround() {
    model::RobotData d(robot.model);
    X_WB = model::basePoseFromFrame(robot.model, d, robot.home_posture, robot.frames.left_sole,
                                    Eigen::Isometry3d::Identity());
  }
};

}  // namespace telewalk::sim::testing
