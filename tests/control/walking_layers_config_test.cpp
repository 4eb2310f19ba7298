// The shipped config/walking_layers.toml loads, and each bad value gives a ConfigError naming its key.
#include "control/simplified_model_controller.hpp"
#include "io/config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace telewalk::control {
namespace {

std::string shippedText() {
  std::ifstream in(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The shipped text with `key = ...` in [table] replaced by `key = value` (appended if absent).
std::string withValue(const std::string& table, const std::string& key, const std::string& value) {
  std::string text = shippedText();
  const std::string header = "\n[" + table + "]";
  const auto t = text.find(header);
  EXPECT_NE(t, std::string::npos) << table;
  const auto next = text.find("\n[", t + header.size());
  const auto k = text.find("\n" + key + " ", t);
  const std::string line = key + " = " + value;
  if (k != std::string::npos && (next == std::string::npos || k < next)) {
    const auto end = text.find('\n', k + 1);
    text.replace(k + 1, end - k - 1, line);
  } else {
    text.insert(t + header.size(), "\n" + line);
  }
  return text;
}

TEST(WalkingLayersConfig, ShippedFileLoadsWithTheDefaults) {
  const auto file = io::ConfigFile::load(std::string(TELEWALK_SOURCE_DIR) + "/config/walking_layers.toml");
  const WalkingLayersOptions o = loadWalkingLayers(file.root());
  const trajectory::WalkingTrajectory::Options d_traj;
  EXPECT_EQ(o.trajectory.control_period_s, d_traj.control_period_s);
  EXPECT_EQ(o.trajectory.planner.horizon_s, d_traj.planner.horizon_s);
  EXPECT_EQ(o.trajectory.planner.max_step_length, d_traj.planner.max_step_length);
  EXPECT_EQ(o.trajectory.planner.switch_over_swing_ratio, d_traj.planner.switch_over_swing_ratio);
  EXPECT_EQ(o.trajectory.feet.swing_height, d_traj.feet.swing_height);
  EXPECT_EQ(o.trajectory.feet.zmp_box.left.y_max, d_traj.feet.zmp_box.left.y_max);
  EXPECT_EQ(o.trajectory.dcm.com_height, d_traj.dcm.com_height);
  const SimplifiedModelController::Options d_ctrl;
  EXPECT_EQ(o.control.type, SimplifiedModelController::Type::Instantaneous);
  EXPECT_EQ(o.control.dcm.kp, d_ctrl.dcm.kp);
  EXPECT_EQ(o.control.zmp_com.k_zmp, d_ctrl.zmp_com.k_zmp);
  EXPECT_EQ(o.control.zmp_com.k_com, d_ctrl.zmp_com.k_com);
  EXPECT_EQ(o.control.zmp_com.measured_zmp_cutoff_hz, d_ctrl.zmp_com.measured_zmp_cutoff_hz);
  EXPECT_EQ(o.control.dcm.ki, d_ctrl.dcm.ki);
  EXPECT_EQ(o.control.dcm.integral_limit, d_ctrl.dcm.integral_limit);
  EXPECT_EQ(o.control.mpc.dcm_weight, d_ctrl.mpc.dcm_weight);
  EXPECT_EQ(o.control.mpc.terminal_dcm_weight, d_ctrl.mpc.terminal_dcm_weight);
  EXPECT_EQ(o.trajectory.dcm.zmp_offset, d_traj.dcm.zmp_offset);
  EXPECT_EQ(o.trajectory.planner.min_angle_variation_deg, d_traj.planner.min_angle_variation_deg);
  EXPECT_EQ(o.control.mpc.horizon_samples, d_ctrl.mpc.horizon_samples);
  EXPECT_EQ(o.control.mpc.sampling_s, d_ctrl.mpc.sampling_s);
  EXPECT_EQ(o.control.mpc.zmp_increment_weight, d_ctrl.mpc.zmp_increment_weight);
  EXPECT_EQ(o.control.mpc.zmp_weight, d_ctrl.mpc.zmp_weight);
  EXPECT_EQ(o.control.mpc.solver, d_ctrl.mpc.solver);
}

TEST(WalkingLayersConfig, MpcSwitch) {
  const auto file = io::ConfigFile::parse(withValue("dcm_controller", "type", "\"mpc\""), "mpc.toml");
  const WalkingLayersOptions o = loadWalkingLayers(file.root());
  EXPECT_EQ(o.control.type, SimplifiedModelController::Type::Mpc);
  SimplifiedModelController c(o.control, o.trajectory);
  EXPECT_EQ(c.dcmController().name(), "mpc");
}

struct BadCase {
  const char* table;
  const char* key;
  const char* value;
  const char* expected_key;  ///< dotted key the error must name
};

class BadValue : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadValue, IsAConfigErrorNamingTheKey) {
  const BadCase& c = GetParam();
  const auto file = io::ConfigFile::parse(withValue(c.table, c.key, c.value), "bad.toml");
  try {
    (void)loadWalkingLayers(file.root());
    FAIL() << c.table << "." << c.key << " = " << c.value << " was accepted";
  } catch (const io::ConfigError& e) {
    EXPECT_EQ(e.key(), c.expected_key) << e.what();
    EXPECT_GT(e.line(), 0) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    WalkingLayers, BadValue,
    ::testing::Values(
        BadCase{"dcm_controller", "kp", "[0.9, 1.8]", "dcm_controller.kp"},        // Kp > I
        BadCase{"dcm_controller", "kp", "[1.8, 1.0]", "dcm_controller.kp"},        // strictly
        BadCase{"dcm_controller", "ki", "[-0.1, 0.0]", "dcm_controller.ki"},
        BadCase{"dcm_controller", "type", "\"pid\"", "dcm_controller.type"},
        BadCase{"dcm_controller", "integral_limit", "-1.0", "dcm_controller.integral_limit"},
        BadCase{"zmp_com_controller", "k_zmp", "[5.0, 3.0]", "zmp_com_controller.k_zmp"},  // Kzmp < omega
        BadCase{"zmp_com_controller", "k_zmp", "[0.0, 3.0]", "zmp_com_controller.k_zmp"},  // Kzmp > 0
        BadCase{"zmp_com_controller", "k_com", "[10.0, 4.0]", "zmp_com_controller.k_com"}, // Kcom > omega
        BadCase{"zmp_com_controller", "measured_zmp_cutoff_hz", "-1.0", "zmp_com_controller.measured_zmp_cutoff_hz"},
        BadCase{"dcm", "com_height", "1.2", "zmp_com_controller.k_zmp"},  // omega 2.86 < k_zmp 3
        BadCase{"dcm", "com_height", "-0.53", "dcm.com_height"},
        BadCase{"dcm", "ds_interpolation", "\"linear\"", "dcm.ds_interpolation"},
        BadCase{"dcm", "zmp_offset", "[0.0]", "dcm.zmp_offset"},
        BadCase{"walking", "control_period_s", "0.0", "walking.control_period_s"},
        BadCase{"planner", "min_width", "0.17", "planner.min_width"},  // above the default nominal_width
        BadCase{"planner", "max_step_length", "0.1", "planner.max_step_length"},
        BadCase{"planner", "merge_point_ratio", "1.5", "planner.merge_point_ratio"},
        BadCase{"planner", "max_step_duration_s", "0.7", "planner.max_step_duration_s"},
        BadCase{"planner", "reference_point", "[-0.1, 0.0]", "planner.reference_point"},
        BadCase{"planner", "step_lenght", "0.2", "planner.step_lenght"},  // misspelt key
        BadCase{"feet", "zmp_box_x", "[-0.1, 0.05]", "feet.zmp_box_x"},   // outside the sole
        BadCase{"feet", "swing_height", "0.0", "feet.swing_height"},
        BadCase{"dcm_mpc", "solver", "\"osqp\"", "dcm_mpc.solver"},
        BadCase{"dcm_mpc", "horizon_samples", "0", "dcm_mpc.horizon_samples"},
        BadCase{"dcm_mpc", "sampling_s", "\"fast\"", "dcm_mpc.sampling_s"},
        BadCase{"dcm_mpc", "zmp_increment_weight", "0.0", "dcm_mpc.zmp_increment_weight"},
        BadCase{"dcm_mpc", "zmp_weight", "-1.0", "dcm_mpc.zmp_weight"},
        BadCase{"dcm_mpc", "solver_settings", "{ max_iterations = -3 }", "dcm_mpc.solver_settings"}));

}  // namespace
}  // namespace telewalk::control
