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
#include <cctype>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "runtime/assets.hpp"
#include "control/walking_controller.hpp"
#include "io/view_server.hpp"
#include "io/operator_link.hpp"
#include "model/kinematics.hpp"
#include "model/robot_description.hpp"

namespace telewalk::runtime {

/// The view's sole rectangles from the robot description.
/// The robot description's geometry the page draws beside the URDF: the sole rectangles and the frames
/// declared as offsets from a link.
inline void setRobotGeometry(const model::RobotDescription& robot, io::ViewServerOptions& o) {
  const model::SoleRectangle& l = robot.contact.sole[0];
  const model::SoleRectangle& r = robot.contact.sole[1];
  o.sole_x = {l.x_min, l.x_max};
  o.sole_y = {l.y_min, l.y_max};
  o.right_sole_x = {r.x_min, r.x_max};
  o.right_sole_y = {r.y_min, r.y_max};
  o.added_frames.clear();
  for (const model::FrameOffset& f : robot.options.added_frames) {
    const Eigen::Quaterniond q(f.X_link_frame.linear());
    const Eigen::Vector3d p = f.X_link_frame.translation();
    o.added_frames.push_back({f.name, f.link, {p.x(), p.y(), p.z()}, {q.x(), q.y(), q.z(), q.w()}});
  }
}

class LiveView {
 public:
  /// Starts serving on 127.0.0.1:port (0: any free port) and prints the address on stderr (stdout
  /// may carry a JSON summary).
  LiveView(int port, const model::RobotDescription& robot, const std::string& solver, int decimation = 2)
      : decimation_(std::max(1, decimation)), robot_(robot), truth_(robot.model) {
    const auto index = findSourceTreeFile("src/apps/view/index.html");
    if (!index) throw std::runtime_error("view: cannot find src/apps/view/index.html in the source tree");
    io::ViewServerOptions o;
    o.port = port;
    o.web_root = index->parent_path();
    o.urdf = robot.urdf_path;
    for (int j = 0; j < robot.model.nJoints(); ++j) o.joint_names.push_back(robot.model.joint(j).name);
    setRobotGeometry(robot, o);
    o.eye_frames = eyeFrames(robot);
    for (int j = 0; j < robot.model.nJoints(); ++j) {
      const std::string& n = robot.model.joint(j).name;
      if (n == "neck_pitch") neck_[0] = j;
      if (n == "neck_roll") neck_[1] = j;
      if (n == "neck_yaw") neck_[2] = j;
    }
    o.mode = "live";
    o.solver = solver;
    server_ = std::make_unique<io::ViewServer>(o);
    frame_.command = {std::nan(""), std::nan(""), std::nan("")};
    fmt::print(stderr, "telewalk view: http://127.0.0.1:{}/ (live)\n", server_->port());
  }

  int port() const { return server_->port(); }
  /// Executed footsteps recorded so far (at most io::ViewFrame::kMaxFootsteps kept).
  int executedFootsteps() const { return frame_.n_executed; }
  /// A page's POST /estop was accepted (latched); one atomic load, for the control loop.
  bool estopRequested() const noexcept { return server_->estopRequested(); }
  /// What the operator page measured and posted (not for the control loop: takes a lock).
  io::ViewPageReport pageReport() const { return server_->pageReport(); }
  /// The link's state for the panel: io::RobotSafety as int, the operator command this cycle used
  /// (its sequence and operator send time, echoed for the page's latency), the link counters.
  void setLink(int safety, std::uint64_t sequence, double sent_s, long received, long accepted, long dropped) noexcept {
    frame_.safety = safety;
    frame_.command_sequence = sequence;
    frame_.command_sent_s = sent_s;
    frame_.link = {received, accepted, dropped};
  }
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
    for (int i = 0; i < 3; ++i) f.neck[i] = neck_[i] >= 0 && neck_[i] < q.size() ? q[neck_[i]] : std::nan("");
    recordTouchdowns(tm, X_WB, q);
    f.published_s = io::systemClockSeconds();
    server_->publish(f);
  }

 private:
  /// The URDF links named like eyes or cameras (at most two, sorted so that a left one comes first),
  /// else the robot description's head frame: the operator page's eye cameras.
  static std::vector<std::string> eyeFrames(const model::RobotDescription& robot) {
    std::vector<std::string> eyes;
    for (const auto& fr : robot.model.frames()) {
      std::string n = fr.name;
      std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if ((n.find("eye") != std::string::npos || n.find("camera") != std::string::npos) && eyes.size() < 2)
        eyes.push_back(fr.name);
    }
    std::sort(eyes.begin(), eyes.end(), [](const std::string& a, const std::string& b) {
      return (a.find('l') == 0) > (b.find('l') == 0);
    });
    if (eyes.empty()) {
      const int h = robot.frames.head;
      eyes.push_back(h >= 0 ? robot.model.frames()[h].name : "head");
    }
    return eyes;
  }
  /// Executed footsteps: at each touchdown the foot sensors report, the sole's ground-truth pose (true
  /// base + measured joints: where the foot really is, not the estimate). Kinematics only then, a few
  /// times a second, into a fixed ring: no allocation.
  void recordTouchdowns(const control::ControllerTelemetry& tm, const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& q) {
    bool fk = false;
    for (int i = 0; i < 2; ++i) {
      const bool c = tm.sensor_contact[i];
      if (c && !was_contact_[i] && q.size() == robot_.model.nJoints()) {
        if (!fk) model::forwardKinematics(robot_.model, truth_, X_WB, q);
        fk = true;
        const Eigen::Isometry3d X = model::framePose(robot_.model, truth_, i == 0 ? robot_.frames.left_sole : robot_.frames.right_sole);
        const Eigen::Matrix3d& R = X.linear();
        io::ViewFrame& f = frame_;
        if (f.n_executed == io::ViewFrame::kMaxFootsteps) {
          std::copy(f.executed.begin() + 1, f.executed.end(), f.executed.begin());
          --f.n_executed;
        }
        f.executed[f.n_executed++] = {X.translation().x(), X.translation().y(), std::atan2(R(1, 0), R(0, 0)), i};
      }
      was_contact_[i] = c;
    }
  }
  static void pose6(const Eigen::Isometry3d& X, std::array<double, 6>& out) {
    const Eigen::Matrix3d& R = X.linear();
    out = {X.translation().x(), X.translation().y(), X.translation().z(), std::atan2(R(2, 1), R(2, 2)),
           std::asin(std::clamp(-R(2, 0), -1.0, 1.0)), std::atan2(R(1, 0), R(0, 0))};
  }
  int decimation_;
  const model::RobotDescription& robot_;
  model::RobotData truth_;
  bool was_contact_[2] = {false, false};  // so that the feet at the start count as the first footsteps
  int neck_[3] = {-1, -1, -1};
  long cycle_ = 0;
  io::ViewFrame frame_;
  std::unique_ptr<io::ViewServer> server_;
};

}  // namespace telewalk::runtime
