// Example 2: the walking controller inside one's own program, against one's own io::RobotInterface.
// The robot here is a stand-in written by the user: each joint reaches its reference with a
// first-order lag and the feet share the weight (a real robot's drivers go in the same four methods).
#include <cmath>
#include <cstdio>
#include <telewalk/control/solver_config.hpp>
#include <telewalk/control/walking_controller.hpp>
#include <telewalk/io/config.hpp>
#include <telewalk/io/robot_interface.hpp>
#include <telewalk/model/robot_description.hpp>

namespace tw = telewalk;

class LaggingRobot final : public tw::io::RobotInterface {
 public:
  LaggingRobot(const tw::model::RobotDescription& robot, double period_s)
      : period_(period_s), q_(robot.home_posture), dq_(Eigen::VectorXd::Zero(q_.size())), q_ref_(q_),
        weight_n_(robot.model.totalMass() * 9.81) {}
  int nJoints() const override { return static_cast<int>(q_.size()); }
  bool read(tw::io::RobotMeasurement& m) override {
    m.time_s = t_;
    m.joint_positions = q_;
    m.joint_velocities = dq_;
    m.left_foot_wrench << 0, 0, weight_n_ / 2, 0, 0, 0;
    m.right_foot_wrench = m.left_foot_wrench;
    return true;
  }
  bool writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) override {
    if (q_ref.size() != q_.size() || !q_ref.allFinite()) return false;
    q_ref_ = q_ref;
    return true;
  }
  void waitForNextCycle() override {  // a real robot sleeps until its next cycle here
    const double a = 1.0 - std::exp(-period_ / 0.02);  // 20 ms joint time constant
    dq_ = a * (q_ref_ - q_) / period_;
    q_ += a * (q_ref_ - q_);
    t_ += period_;
  }
  double periodSeconds() const override { return period_; }
  std::string describe() const override { return "a lagging kinematic robot (example)"; }

 private:
  double period_, t_ = 0;
  Eigen::VectorXd q_, dq_, q_ref_;
  double weight_n_;
};

int main() {
  // The robot description and the controller's config, as installed under share/telewalk.
  const std::string data = TELEWALK_DATA_DIR;
  const auto robot = tw::model::RobotDescription::load(data + "/models/icub/robot.toml");
  const tw::io::ConfigFile file = tw::io::ConfigFile::load(data + "/config/walk_short.toml");
  const auto options = tw::control::WalkingControllerOptions::fromConfig(file.root(), robot);
  const double period = options.layers.trajectory.control_period_s;
  auto solver = tw::control::makeSolverFromConfig(file.root().table("solver"));
  const std::string solver_name(solver->name());
  tw::control::WalkingController controller(robot, options, std::move(solver));
  LaggingRobot hw(robot, period);

  tw::io::RobotMeasurement m;
  m.joint_positions.resize(hw.nJoints());
  m.joint_velocities.resize(hw.nJoints());
  hw.read(m);
  controller.reset(m);
  Eigen::VectorXd q_ref = robot.home_posture;
  const double x0 = controller.midFeetFrame(0).translation().x();
  const int cycles = static_cast<int>(8.0 / period);
  for (int k = 0; k < cycles; ++k) {
    hw.read(m);
    if (k == static_cast<int>(1.0 / period)) controller.setCommand(tw::trajectory::PlannerCommand::goal(0.4, 0.0), m.time_s);
    controller.step(m, q_ref);
    hw.writePositionReferences(q_ref);
    hw.waitForNextCycle();
  }
  const double advanced = controller.midFeetFrame(m.time_s).translation().x() - x0;
  std::printf("%s: %d cycles at %.0f Hz with %s, planned mid-feet frame advanced %.3f m, %ld held cycles\n",
              hw.describe().c_str(), cycles, 1.0 / period, solver_name.c_str(),
              advanced, controller.failures());
  return advanced > 0.2 && controller.failures() == 0 && q_ref.allFinite() ? 0 : 1;
}
