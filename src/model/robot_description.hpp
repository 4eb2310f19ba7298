#pragma once
// A robot as the controller sees it: the URDF-built RobotModel plus the robot TOML (which joints are
// controlled, the values of the locked ones, the frames the controller uses, the home posture).
#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "model/robot_model.hpp"

namespace telewalk::model {

/// Frame indices (into RobotModel::frames()) of the frames the controller needs.
struct RobotFrames {
  int left_sole = -1, right_sole = -1;
  int left_hand = -1, right_hand = -1;
  int head = -1, torso = -1, base = -1;
};

struct RobotDescription {
  std::string name;
  std::filesystem::path toml_path, urdf_path;
  ModelOptions options;
  RobotModel model;
  RobotFrames frames;
  Eigen::VectorXd home_posture;  ///< [rad or m], size model.nJoints(), inside the joint limits

  /// Loads robot.toml and its URDF. Every error is an io::ConfigError naming the TOML file, the line,
  /// the key and what was expected (URDF problems are reported at the key that names the URDF).
  static RobotDescription load(const std::filesystem::path& robot_toml);
};

}  // namespace telewalk::model
