#pragma once
// The iCub standing in its home posture with whole-body references at its current state.
#include "control/whole_body_qp.hpp"
#include "model/stance.hpp"
#include "solvers/registry.hpp"

namespace telewalk::control {

struct Fixture {
  model::RobotDescription robot = model::RobotDescription::load(TELEWALK_SOURCE_DIR "/models/icub/robot.toml");
  model::RobotData data{robot.model};
  Eigen::Isometry3d X_WB;
  Eigen::VectorXd s;
  WholeBodyQpReferences ref;
  Fixture() {
    s = robot.home_posture;
    X_WB = model::basePoseFromFrame(robot.model, data, s, robot.frames.left_sole, Eigen::Isometry3d::Identity());
    // References at the current state.
    ref.com_position = model::centerOfMass(data);
    ref.left_foot = model::framePose(robot.model, data, robot.frames.left_sole);
    ref.right_foot = model::framePose(robot.model, data, robot.frames.right_sole);
    ref.left_hand = model::framePose(robot.model, data, robot.frames.left_hand);
    ref.right_hand = model::framePose(robot.model, data, robot.frames.right_hand);
    ref.torso_orientation = model::framePose(robot.model, data, robot.frames.torso).linear();
    ref.head_orientation = model::framePose(robot.model, data, robot.frames.head).linear();
    ref.posture = s;
  }
  // Runs `cycles` of solve + integrate; returns false at the first unusable result.
  bool run(WholeBodyQp& qp, int cycles, double dt = 0.01) {
    for (int k = 0; k < cycles; ++k) {
      model::forwardKinematics(robot.model, data, X_WB, s);
      const auto& r = qp.solve(data, s, ref, dt);
      if (!r.isSolutionUsable()) return false;
      model::integrateConfiguration(X_WB, s, qp.velocity(), dt);
    }
    model::forwardKinematics(robot.model, data, X_WB, s);
    return true;
  }
};

}  // namespace telewalk::control
