#include "control/simplified_model_controller.hpp"

#include "io/config.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace telewalk::control {

SimplifiedModelController::Options SimplifiedModelController::Options::fromConfig(const io::ConfigTable& root,
                                                                                 double omega) {
  Options o;
  if (auto t = root.optionalTable("dcm_controller")) {
    o.type = t->getChoice("type", "instantaneous", {"instantaneous", "mpc"}) == "mpc" ? Type::Mpc : Type::Instantaneous;
    o.dcm = DcmController::Options::fromConfig(*t);
  }
  if (auto t = root.optionalTable("zmp_com_controller"))
    o.zmp_com = ZmpComController::Options::fromConfig(*t, omega);
  else if (const std::string err = o.zmp_com.check(omega); !err.empty())
    root.fail("zmp_com_controller", "default gains: " + err);
  if (auto t = root.optionalTable("dcm_mpc")) o.mpc = DcmMpc::Options::fromConfig(*t);
  return o;
}

WalkingLayersOptions loadWalkingLayers(const io::ConfigTable& root, const trajectory::RobotWalkingGeometry* robot) {
  WalkingLayersOptions o;
  o.trajectory = trajectory::WalkingTrajectory::Options::fromConfig(root, robot);
  o.control = SimplifiedModelController::Options::fromConfig(root, o.trajectory.dcm.omega());
  return o;
}

namespace {
SoleReference sole(const trajectory::FootState& f) {
  SoleReference s;
  s.X_WSole = Eigen::Translation3d(f.pose.x, f.pose.y, f.z) * Eigen::AngleAxisd(f.pose.yaw, Eigen::Vector3d::UnitZ());
  s.V_WSole.head<3>() = f.v_W;
  s.V_WSole.tail<3>() = Eigen::Vector3d(0.0, 0.0, f.yaw_rate);
  s.in_contact = f.in_contact;
  return s;
}
}  // namespace

void fillFeet(const trajectory::WalkingReference& ref, WholeBodyReference& out) {
  out.t_s = ref.t_s;
  out.left = sole(ref.left);
  out.right = sole(ref.right);
  out.dcm_reference_W = ref.dcm.dcm;
}

SimplifiedModelController::SimplifiedModelController(const Options& options,
                                                     const trajectory::WalkingTrajectory::Options& traj)
    : options_(options), dt_(traj.control_period_s), omega_(traj.dcm.omega()), zmp_com_(options.zmp_com) {
  const double fc = options.zmp_com.measured_zmp_cutoff_hz;
  zmp_alpha_ = fc > 0.0 ? 1.0 - std::exp(-2.0 * std::numbers::pi * fc * dt_) : 1.0;
  if (options.type == Type::Mpc)
    dcm_ = std::make_unique<DcmMpc>(options.mpc, omega_, options.dcm, dt_);
  else
    dcm_ = std::make_unique<DcmController>(options.dcm, dt_);
}

void SimplifiedModelController::reset(const SimplifiedModelMeasurement& m) {
  dcm_->reset(m.zmp_W);
  com_star_ = m.com_W;
  zmp_filtered_ = m.zmp_W;
  has_last_zmp_ = false;
}

const WholeBodyReference& SimplifiedModelController::update(double t_s, const trajectory::WalkingTrajectory& plan,
                                                            const SimplifiedModelMeasurement& m) {
  plan.evaluate(t_s, reference_);
  const Eigen::Vector2d dcm = m.com_W + m.com_velocity_W / omega_;
  const DcmControlOutput& u = dcm_->update({t_s, dcm, &plan});
  zmp_filtered_ += zmp_alpha_ * (m.zmp_W - zmp_filtered_);
  const Eigen::Vector2d v = zmp_com_.computeComVelocity(u.zmp_W, zmp_filtered_, reference_.dcm.com,
                                                        reference_.dcm.com_velocity, m.com_W);
  com_star_ += v * dt_;
  // The statistics compare with the previous cycle's output_, so before fillFeet() overwrites it.
  plan.supportPolygonAt(t_s, plan.options().feet.zmp_box, zmp_polygon_);
  ZmpStats& st = zmp_stats_;
  ++st.cycles;
  const double clip = (u.zmp_demanded_W - u.zmp_W).norm();
  if (clip > 0.0) ++st.clipped_cycles;
  st.max_clip_m = std::max(st.max_clip_m, clip);
  st.max_violation_m = std::max(st.max_violation_m, zmp_polygon_.violation(u.zmp_W));
  if (has_last_zmp_) {
    const double step = (u.zmp_W - output_.zmp_W).norm();
    if (reference_.left.in_contact == output_.left.in_contact && reference_.right.in_contact == output_.right.in_contact) {
      // Running mean of the squares (no storage), kept as its root.
      ++st.step_cycles;
      const double n = static_cast<double>(st.step_cycles);
      st.rms_step_m = std::sqrt(st.rms_step_m * st.rms_step_m + (step * step - st.rms_step_m * st.rms_step_m) / n);
      if (step > st.max_step_m) {
        st.max_step_m = step;
        st.t_max_step_s = t_s;
      }
    } else {
      st.max_step_switch_m = std::max(st.max_step_switch_m, step);
    }
  }
  has_last_zmp_ = true;
  fillFeet(reference_, output_);
  output_.com_position_W = {com_star_.x(), com_star_.y(), reference_.com_height};
  output_.com_velocity_W = {v.x(), v.y(), 0.0};
  output_.zmp_W = u.zmp_W;
  output_.dcm_measured_W = dcm;
  output_.zmp_saturated = u.saturated;
  output_.solver_ok = u.solver_ok;
  return output_;
}

}  // namespace telewalk::control
