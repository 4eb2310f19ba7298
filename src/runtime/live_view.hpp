#pragma once
// The live 3D view of a running walk: an io::ViewServer plus a preallocated io::ViewFrame filled from
// the walking controller once per cycle. publish() is noexcept and allocates nothing (the server
// thread formats and sends); it forwards every `decimation`-th cycle (default 2: 50 Hz at 100 Hz).
// Wiring in a control loop (see the report of issue 8):
//   std::optional<runtime::LiveView> view;
//   if (options.view_port > 0) view.emplace(options.view_port, robot, summary.solver);
//   ... each cycle, after controller.step(...):
//   if (view) view->publish(controller, plant.trueBasePose(), m.joint_positions, t);
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "runtime/assets.hpp"
#include "control/walking_controller.hpp"
#include "io/view_server.hpp"
#include "model/robot_description.hpp"

namespace telewalk::runtime {

/// The view's sole rectangles from the robot description.
inline void setSoles(const model::RobotDescription& robot, io::ViewServerOptions& o) {
  const model::SoleRectangle& l = robot.contact.sole[0];
  const model::SoleRectangle& r = robot.contact.sole[1];
  o.sole_x = {l.x_min, l.x_max};
  o.sole_y = {l.y_min, l.y_max};
  o.right_sole_x = {r.x_min, r.x_max};
  o.right_sole_y = {r.y_min, r.y_max};
}

class LiveView {
 public:
  /// Starts serving on 127.0.0.1:port (0: any free port) and prints the address on stderr (stdout
  /// may carry a JSON summary).
  LiveView(int port, const model::RobotDescription& robot, const std::string& solver, int decimation = 2)
      : decimation_(std::max(1, decimation)) {
    const auto index = findSourceTreeFile("src/apps/view/index.html");
    if (!index) throw std::runtime_error("view: cannot find src/apps/view/index.html in the source tree");
    io::ViewServerOptions o;
    o.port = port;
    o.web_root = index->parent_path();
    o.urdf = robot.urdf_path;
    for (int j = 0; j < robot.model.nJoints(); ++j) o.joint_names.push_back(robot.model.joint(j).name);
    setSoles(robot, o);
    o.mode = "live";
    o.solver = solver;
    server_ = std::make_unique<io::ViewServer>(o);
    frame_.command = {std::nan(""), std::nan(""), std::nan("")};
    fmt::print(stderr, "telewalk view: http://127.0.0.1:{}/ (live)\n", server_->port());
  }

  int port() const { return server_->port(); }
  /// The operator's treadmill command shown on the panel: speed [m/s], heading [rad]; NaN: none.
  void setOperatorCommand(double speed_mps, double heading_rad) noexcept {
    frame_.command = {speed_mps, heading_rad, std::nan("")};
  }

  void publish(const control::WalkingController& c, const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& q,
               double t) noexcept {
    if (cycle_++ % decimation_ != 0) return;
    const control::ControllerTelemetry& tm = c.telemetry();
    io::ViewFrame& f = frame_;
    f.t = t;
    const Eigen::Matrix3d& R = X_WB.linear();
    f.base = {X_WB.translation().x(), X_WB.translation().y(), X_WB.translation().z(), std::atan2(R(2, 1), R(2, 2)),
              std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))};
    f.n_joints = std::min<int>(static_cast<int>(q.size()), io::ViewFrame::kMaxJoints);
    for (int j = 0; j < f.n_joints; ++j) f.joints[j] = q[j];
    for (int i = 0; i < 3; ++i) {
      f.com_measured[i] = tm.com_measured[i];
      f.com_desired[i] = tm.com_desired[i];
      f.left_foot[i] = tm.feet_measured[0].translation()[i];
      f.right_foot[i] = tm.feet_measured[1].translation()[i];
    }
    for (int i = 0; i < 2; ++i) {
      f.dcm_measured[i] = tm.dcm_measured[i];
      f.dcm_desired[i] = tm.dcm_desired[i];
      f.zmp_measured[i] = tm.zmp_measured[i];
      f.zmp_desired[i] = tm.zmp_desired[i];
      f.contact[i] = tm.feet_contact[i] ? 1 : 0;
      const Eigen::Matrix3d& Rf = tm.feet_measured[i].linear();
      f.feet_yaw[i] = std::atan2(Rf(1, 0), Rf(0, 0));
    }
    pose6(tm.hands_measured[0], f.left_hand);
    pose6(tm.hands_measured[1], f.right_hand);
    pose6(tm.hands_desired[0], f.left_hand_target);
    pose6(tm.hands_desired[1], f.right_hand_target);
    const trajectory::FootstepPlan& plan = c.trajectory().footstepsAt(t);
    int n = 0;
    f.footsteps[n++] = {plan.left_start.x, plan.left_start.y, plan.left_start.yaw, 0};
    f.footsteps[n++] = {plan.right_start.x, plan.right_start.y, plan.right_start.yaw, 1};
    for (const auto& s : plan.steps) {
      if (n >= io::ViewFrame::kMaxFootsteps) break;
      f.footsteps[n++] = {s.pose.x, s.pose.y, s.pose.yaw, s.foot == trajectory::Foot::Left ? 0 : 1};
    }
    f.n_footsteps = n;
    f.qp_solve_time_s = tm.qp_solve_time_s;
    f.qp_status = static_cast<int>(tm.qp_status);
    server_->publish(f);
  }

 private:
  static void pose6(const Eigen::Isometry3d& X, std::array<double, 6>& out) {
    const Eigen::Matrix3d& R = X.linear();
    out = {X.translation().x(), X.translation().y(), X.translation().z(), std::atan2(R(2, 1), R(2, 2)),
           std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))};
  }
  int decimation_;
  long cycle_ = 0;
  io::ViewFrame frame_;
  std::unique_ptr<io::ViewServer> server_;
};

}  // namespace telewalk::runtime
