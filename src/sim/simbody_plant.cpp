#include "sim/simbody_plant.hpp"
#include "sim/cycle_timing.hpp"
#include "sim/plant_truth.hpp"
#include "sim/sensor_pipeline.hpp"

#include <Simbody.h>
#include <Eigen/LU>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "io/config.hpp"

namespace telewalk::sim {

constexpr double kPi = 3.14159265358979323846;

SimbodyPlantOptions SimbodyPlantOptions::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  for (const char* k : {"servo_kp", "servo_kd", "servo_gains"})
    if (t.has(k))
      t.fail(k, "servo gains belong to the robot: remove them here and set servo_kp / servo_kd in the robot TOML's "
                "[joint_groups.*] tables (joints in no group get servo_default_stiffness * m g h_com)");
  std::vector<std::string> known{"period_s", "integrator", "accuracy", "max_step_s", "fixed_step_s", "gravity_mps2",
                                 "contact_stiffness_npm", "contact_damping_nspm", "friction_coefficient",
                                 "friction_transition_mps", "friction_model", "friction_stiffness_npm",
                                 "friction_damping_nspm", "servo_default_stiffness", "servo_default_damping_s",
                                 "fall_height_ratio", "body_ground_clearance_m"};
  // The table's time-true keys are read by CycleTimingOptions::fromConfig (sim/cycle_timing.hpp), its
  // engine keys (engine, [sim.mujoco]) by EngineOptions::fromConfig (sim/engine.hpp).
  for (const std::string& k : CycleTimingOptions::configKeys()) known.push_back(k);
  for (const char* k : {"engine", "mujoco"}) known.push_back(k);
  t.rejectUnknownKeys(known);
  SimbodyPlantOptions o;
  o.period_s = t.getDouble("period_s", o.period_s, Range{1e-4, 0.1});
  o.integrator =
      t.getChoice("integrator", o.integrator, {"semi-explicit-euler2", "runge-kutta-merson", "semi-explicit-euler"});
  o.accuracy = t.getDouble("accuracy", o.accuracy, Range{1e-8, 0.1});
  o.max_step_s = t.getDouble("max_step_s", o.max_step_s, Range{1e-6, 0.01});
  o.fixed_step_s = t.getDouble("fixed_step_s", o.fixed_step_s, Range{0, 0.01});
  o.gravity_mps2 = t.getDouble("gravity_mps2", o.gravity_mps2, Range{0, 30});
  o.contact_stiffness_npm = t.getDouble("contact_stiffness_npm", o.contact_stiffness_npm, Range{1e2, 1e8});
  // At most 1e6 N s/m (1e308 stopped Simbody's integrator with an exception; 1e6 still walks).
  o.contact_damping_nspm = t.getDouble("contact_damping_nspm", o.contact_damping_nspm, Range{0, 1e6});
  o.friction_coefficient = t.getDouble("friction_coefficient", o.friction_coefficient, Range{0, 5});
  o.friction_transition_mps = t.getDouble("friction_transition_mps", o.friction_transition_mps, Range{1e-4, 1});
  o.friction_model = t.getChoice("friction_model", o.friction_model, {"regularised", "bristle"});
  o.friction_stiffness_npm = t.getDouble("friction_stiffness_npm", o.friction_stiffness_npm, Range{1e2, 1e8});
  o.friction_damping_nspm = t.getDouble("friction_damping_nspm", o.friction_damping_nspm, Range{0, 1e6});
  o.servo_default_stiffness = t.getDouble("servo_default_stiffness", o.servo_default_stiffness, Range{0.0, 1e3, true, false});
  o.servo_default_damping_s = t.getDouble("servo_default_damping_s", o.servo_default_damping_s, Range{0.0, 1.0});
  o.fall_height_ratio = t.getDouble("fall_height_ratio", o.fall_height_ratio, Range::open(0, 1));
  o.body_ground_clearance_m = t.getDouble("body_ground_clearance_m", o.body_ground_clearance_m, Range{0, 0.5});
  if (o.max_step_s > o.period_s) t.fail("max_step_s", "must not exceed period_s");
  if (o.fixed_step_s > 0) {
    const double steps = o.period_s / o.fixed_step_s;
    if (std::abs(steps - std::round(steps)) > 1e-6)
      t.fail("fixed_step_s", fmt::format("period_s ({}) must be a whole multiple of it, got {} steps per period", o.period_s, steps));
  } else if (o.integrator == "semi-explicit-euler") {
    t.fail("integrator", "semi-explicit-euler has no error estimate: set fixed_step_s > 0");
  }
  return o;
}

namespace {

SimTK::Vec3 toVec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

SimTK::Transform toTransform(const Eigen::Isometry3d& X) {
  SimTK::Mat33 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = X.linear()(r, c);
  return SimTK::Transform(SimTK::Rotation(R, true), toVec3(X.translation()));
}

Eigen::Isometry3d toIsometry(const SimTK::Transform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = X.R().asMat33()(r, c);
    out.translation()[r] = X.p()[r];
  }
  return out;
}

struct ContactPoint {
  SimTK::MobilizedBodyIndex body;
  SimTK::Vec3 station;  // in the body frame
  int foot;             // 0 left, 1 right, -1 another body
};

// The terrain with its contact law, trigonometry done once.
class Ground {
 public:
  Ground(const TerrainOptions& t, const SimbodyPlantOptions& o)
      : t_(t), k_(t.stiffness_npm > 0 ? t.stiffness_npm : o.contact_stiffness_npm),
        c_(t.damping_nspm >= 0 ? t.damping_nspm : o.contact_damping_nspm),
        mu_(t.friction_coefficient >= 0 ? t.friction_coefficient : o.friction_coefficient),
        v_transition_(o.friction_transition_mps), bristle_(o.friction_model == "bristle"),
        k_t_(o.friction_stiffness_npm), c_t_(o.friction_damping_nspm) {}
  double height(double x, double y) const { return t_.isFlat() ? 0.0 : t_.height(x, y); }
  bool bristle() const { return bristle_; }

  // The bristle model's friction (friction_model = "bristle"): each contact point carries the tangential
  // deflection z [m] of an elastic bristle (a state), the force is -k_t z - c_t v_t capped at mu fn. While
  // it sticks the bristle follows the point (z_dot = v_t), so a loaded foot under a tangential load below
  // mu fn does not creep as it does under the regularised law (which slides at v_transition * F_t / (mu fn)).
  // At the cap the bristle stops growing (slip), and relaxes to the cap over kRelax_s when the cap shrinks;
  // out of contact it relaxes to zero. Every rate is bounded by |v_t| or 1 / kRelax_s: no stiffness beyond
  // the normal contact's.
  static constexpr double kRelax_s = 0.005;
  SimTK::Vec3 force(const SimTK::Vec3& p, const SimTK::Vec3& v, const SimTK::Vec3& z, SimTK::Vec3& z_dot) const {
    const double h = height(p[0], p[1]);
    if (p[2] >= h) {
      z_dot = -z / kRelax_s;
      return SimTK::Vec3(0);
    }
    const SimTK::Vec3 n = t_.slope_deg == 0 ? SimTK::Vec3(0, 0, 1) : toVec3(t_.normal(p[0], p[1]));
    const double depth = (h - p[2]) * n[2];
    const double vn = ~v * n;
    const double fn = std::max(0.0, k_ * depth - c_ * vn);
    const SimTK::Vec3 vt = v - vn * n;
    const SimTK::Vec3 zt = z - (~z * n) * n;
    const double cap = mu_ * fn;
    SimTK::Vec3 ft = -k_t_ * zt - c_t_ * vt;
    z_dot = vt - (~z * n) * n / kRelax_s;  // the bristle stays in the tangent plane
    const double ft_norm = ft.norm();
    if (ft_norm > cap) {
      ft *= cap / ft_norm;
      const double zt_norm = zt.norm(), z_cap = cap / k_t_;
      if (zt_norm > 1e-15) {
        const SimTK::Vec3 e = zt / zt_norm;
        const double outward = ~vt * e;
        if (outward > 0) z_dot -= outward * e;                        // slipping: the bristle stops growing
        if (zt_norm > z_cap) z_dot -= (zt_norm - z_cap) / kRelax_s * e;  // a smaller cap: shorten it
      }
    }
    return fn * n + ft;
  }

  // Force of the ground on a point at p moving with v: a linear spring-damper along the ground normal
  // (pushing only, on the penetration measured along the normal) and regularised Coulomb friction in
  // the tangent plane.
  SimTK::Vec3 force(const SimTK::Vec3& p, const SimTK::Vec3& v) const {
    const double h = height(p[0], p[1]);
    if (p[2] >= h) return SimTK::Vec3(0);
    const SimTK::Vec3 n = t_.slope_deg == 0 ? SimTK::Vec3(0, 0, 1) : toVec3(t_.normal(p[0], p[1]));
    const double depth = (h - p[2]) * n[2];
    const double vn = ~v * n;
    const double fn = std::max(0.0, k_ * depth - c_ * vn);
    const SimTK::Vec3 vt = v - vn * n;
    const double vt_norm = vt.norm();
    const double scale = mu_ * fn / std::max(vt_norm, 1e-12) * std::min(1.0, vt_norm / v_transition_);
    return fn * n - scale * vt;
  }

 private:
  TerrainOptions t_;
  double k_, c_, mu_, v_transition_;
  bool bristle_;
  double k_t_, c_t_;
};

struct ScheduledPush {
  SimTK::MobilizedBodyIndex body;
  SimTK::Vec3 station;  // the body's centre of mass
  SimTK::Vec3 force;    // in Ground
  double from_s, until_s;
  // Phase-triggered pushes wait (from_s = until_s = inf) until their phase comes after `armed_s`.
  PushOptions::Phase phase = PushOptions::Phase::Any;
  double armed_s = 0, duration_s = 0;
  std::string name;
};

class ContactForce {
 public:
  ContactForce(const SimTK::SimbodyMatterSubsystem& matter, const std::vector<ContactPoint>& points, const Ground& ground,
               const std::vector<ScheduledPush>& pushes)
      : matter_(matter), points_(points), ground_(ground), pushes_(pushes) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<SimTK::Vec3>&,
                 SimTK::Vector&) const {
    if (ground_.bristle()) {
      // The bristle deflections are states: their derivatives are written with the forces.
      SimTK::Vector& z_dot = z_subsystem_->updZDot(s);
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const ContactPoint& c = points_[i];
        const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(c.body);
        SimTK::Vec3 zd;
        const SimTK::Vec3 f = pointForce(s, i, &zd);
        for (int k = 0; k < 3; ++k) z_dot[z_first_ + static_cast<int>(3 * i) + k] = zd[k];
        if (f != SimTK::Vec3(0)) mb.applyForceToBodyPoint(s, c.station, f, body_forces);
      }
    } else {
      for (const ContactPoint& c : points_) {
        const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(c.body);
        const SimTK::Vec3 p = mb.findStationLocationInGround(s, c.station);
        if (p[2] >= ground_.height(p[0], p[1])) continue;
        const SimTK::Vec3 v = mb.findStationVelocityInGround(s, c.station);
        mb.applyForceToBodyPoint(s, c.station, ground_.force(p, v), body_forces);
      }
    }
    const double t = s.getTime();
    if (push_until_ > t && push_from_ <= t)
      matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(1)).applyForceToBodyPoint(s, SimTK::Vec3(0), push_, body_forces);
    for (const ScheduledPush& p : pushes_)
      if (p.from_s <= t && t < p.until_s)
        matter_.getMobilizedBody(p.body).applyForceToBodyPoint(s, p.station, p.force, body_forces);
  }
  // Force of the ground on contact point i in state s (and the bristle's rate, if asked).
  SimTK::Vec3 pointForce(const SimTK::State& s, std::size_t i, SimTK::Vec3* z_dot = nullptr) const {
    const ContactPoint& c = points_[i];
    const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(c.body);
    const SimTK::Vec3 p = mb.findStationLocationInGround(s, c.station);
    const SimTK::Vec3 v = mb.findStationVelocityInGround(s, c.station);
    if (!ground_.bristle()) return ground_.force(p, v);
    const SimTK::Vector& z = z_subsystem_->getZ(s);
    const int k = z_first_ + static_cast<int>(3 * i);
    SimTK::Vec3 zd;
    const SimTK::Vec3 f = ground_.force(p, v, SimTK::Vec3(z[k], z[k + 1], z[k + 2]), zd);
    if (z_dot) *z_dot = zd;
    return f;
  }
  // Allocates the bristle states (3 per contact point) in the force subsystem's z.
  void allocateStates(const SimTK::Subsystem& subsystem, SimTK::State& s) const {
    if (!ground_.bristle()) return;
    z_subsystem_ = &subsystem;
    z_first_ = subsystem.allocateZ(s, SimTK::Vector(static_cast<int>(3 * points_.size()), 0.0));
  }
  void setPush(const SimTK::Vec3& f, double from, double until) {
    push_ = f;
    push_from_ = from;
    push_until_ = until;
  }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  const std::vector<ContactPoint>& points_;
  const Ground& ground_;
  const std::vector<ScheduledPush>& pushes_;
  mutable const SimTK::Subsystem* z_subsystem_ = nullptr;
  mutable int z_first_ = 0;
  SimTK::Vec3 push_{0};
  double push_from_ = 0, push_until_ = -1;
};

// Joint position servos: tau = clamp(kp (q_ref - q) - kd q_dot, +-effort) - friction(q_dot), the
// friction Coulomb (smoothed over +-kFrictionBand_radps) plus viscous. The references live here (not in
// the State) so that changing them does not restart the integrator; whoever changes them must
// invalidate the State's cached forces (see SimbodyPlant::writePositionReferences).
// Under a torque command (io::JointTorqueCommand) the same joints apply instead
//   tau = clamp(tau_ff(t) + kp_c (s_ref - q) + kd_c (s_dot_ref - q_dot), +-effort) - friction(q_dot),
// the joint impedance evaluated continuously (the motor controller's own loop) and the feed-forward
// torque through the motor's first-order torque loop of bandwidth f (the group's torque_bandwidth_hz):
// a command written at t_c moves the delivered feed-forward from its value then, d_c, towards the new
// one as tau_ff(t) = cmd + (d_c - cmd) exp(-(t - t_c) 2 pi f), exact for a command held between writes
// and a function of time only (no extra state, no integrator restart).
class ServoForce {
 public:
  static constexpr double kFrictionBand_radps = 0.1;
  ServoForce(const SimTK::SimbodyMatterSubsystem& matter, const std::vector<int>& joint_q, const std::vector<int>& joint_u,
             Eigen::VectorXd kp, Eigen::VectorXd kd, Eigen::VectorXd effort, Eigen::VectorXd coulomb,
             Eigen::VectorXd viscous, Eigen::VectorXd torque_bandwidth_hz)
      : matter_(matter), joint_q_(joint_q), joint_u_(joint_u), kp_(std::move(kp)), kd_(std::move(kd)),
        effort_(std::move(effort)), coulomb_(std::move(coulomb)), viscous_(std::move(viscous)),
        bandwidth_radps_(2 * kPi * torque_bandwidth_hz), q_ref_(Eigen::VectorXd::Zero(kp_.size())),
        delivered_at_command_(Eigen::VectorXd::Zero(kp_.size())) {
    command_.resize(static_cast<int>(kp_.size()));
  }
  // The joints' coordinates are read by index (see SimbodyPlant::reset) rather than per mobilizer:
  // four State look-ups per joint and evaluation were measurable.
  void add(const SimTK::State& s, SimTK::Vector& mobility_forces) const {
    const SimTK::Vector& q = matter_.getQ(s);
    const SimTK::Vector& v = matter_.getU(s);
    const double t = s.getTime();
    for (std::size_t j = 0; j < joint_u_.size(); ++j) {
      const int k = static_cast<int>(j);
      const double u = v[joint_u_[j]];
      const double qj = q[joint_q_[j]];
      const double tau = torque_mode_ ? feedforward(k, t) + command_.stiffness[k] * (command_.position[k] - qj) +
                                            command_.damping[k] * (command_.velocity[k] - u)
                                      : kp_[k] * (q_ref_[k] - qj) - kd_[k] * u;
      const double friction = coulomb_[k] * std::clamp(u / kFrictionBand_radps, -1.0, 1.0) + viscous_[k] * u;
      mobility_forces[joint_u_[j]] += std::clamp(tau, -effort_[k], effort_[k]) - friction;
    }
  }
  /// Position references from now on (leaves torque mode).
  void setReference(const Eigen::Ref<const Eigen::VectorXd>& q_ref) {
    q_ref_ = q_ref;
    torque_mode_ = false;
  }
  /// A torque command from time t_s on (enters torque mode); the delivered feed-forward starts from
  /// its value at t_s (0 when coming from position mode).
  void setTorqueCommand(const io::JointTorqueCommand& c, double t_s) {
    for (int k = 0; k < delivered_at_command_.size(); ++k)
      delivered_at_command_[k] = torque_mode_ ? feedforward(k, t_s) : 0.0;
    command_ = c;  // same sizes (checked by the plant): no allocation
    command_time_s_ = t_s;
    torque_mode_ = true;
  }
  const Eigen::VectorXd& reference() const { return q_ref_; }
  bool torqueMode() const { return torque_mode_; }

 private:
  double feedforward(int k, double t) const {
    const double cmd = command_.feedforward_torque[k];
    if (!(bandwidth_radps_[k] > 0)) return cmd;
    return cmd + (delivered_at_command_[k] - cmd) * std::exp(-std::max(0.0, t - command_time_s_) * bandwidth_radps_[k]);
  }

  const SimTK::SimbodyMatterSubsystem& matter_;
  const std::vector<int>& joint_q_;
  const std::vector<int>& joint_u_;
  Eigen::VectorXd kp_, kd_, effort_, coulomb_, viscous_, bandwidth_radps_;
  Eigen::VectorXd q_ref_;
  bool torque_mode_ = false;
  io::JointTorqueCommand command_;
  Eigen::VectorXd delivered_at_command_;
  double command_time_s_ = 0;
};

// Motor reflected inertia J (rotor inertia x gear ratio^2) on the joints' diagonal of the mass matrix,
// as a force: Simbody 3.7 has no mobilizer armature. With a0 the accelerations under every other force
// and Lambda the joint block of M^-1, the accelerations of (M + J) udot = f - C are those of M under
// the extra joint torque tau = -J udot_joints = -(I + J Lambda)^-1 J a0_joints. Lambda is taken once
// per control cycle (the configuration moves by millidegrees in 10 ms); a0 is exact at every evaluation.
class RotorInertia {
 public:
  RotorInertia(const SimTK::SimbodyMatterSubsystem& matter, const std::vector<int>& joint_u, Eigen::VectorXd J)
      : matter_(matter), joint_u_(joint_u), J_(std::move(J)), K_(Eigen::MatrixXd::Zero(J_.size(), J_.size())),
        A_(K_), J_diag_(K_), lu_(static_cast<int>(J_.size())), a0_(Eigen::VectorXd::Zero(J_.size())),
        tau_(Eigen::VectorXd::Zero(J_.size())) {
    J_diag_.diagonal() = J_;
  }
  // K = (I + J Lambda)^-1 J at the state's configuration (realized to Position at least).
  void update(const SimTK::State& s) {
    matter_.calcMInv(s, minv_);
    const int n = static_cast<int>(J_.size());
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) A_(r, c) = (r == c ? 1.0 : 0.0) + J_[r] * minv_(joint_u_[r], joint_u_[c]);
    lu_.compute(A_);
    K_.noalias() = lu_.solve(J_diag_);
  }
  // Adds tau to mobility_forces, given all the other applied forces.
  void add(const SimTK::State& s, const SimTK::Vector_<SimTK::SpatialVec>& body_forces,
           SimTK::Vector& mobility_forces) const {
    matter_.calcResidualForceIgnoringConstraints(s, mobility_forces, body_forces, SimTK::Vector(), residual_);
    residual_ *= -1;  // f_applied - f_inertial
    matter_.multiplyByMInv(s, residual_, udot0_);
    for (std::size_t j = 0; j < joint_u_.size(); ++j) a0_[static_cast<int>(j)] = udot0_[joint_u_[j]];
    tau_.noalias() = -K_ * a0_;
    for (std::size_t j = 0; j < joint_u_.size(); ++j) mobility_forces[joint_u_[j]] += tau_[static_cast<int>(j)];
  }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  const std::vector<int>& joint_u_;
  Eigen::VectorXd J_;
  Eigen::MatrixXd K_, A_, J_diag_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  SimTK::Matrix minv_;
  mutable SimTK::Vector residual_, udot0_;
  mutable Eigen::VectorXd a0_, tau_;
};

// Every force on the robot in one element, so that the reflected inertia sees all the others: gravity
// (here rather than Simbody's element, whose share another element cannot read), contact and pushes,
// servos.
class PlantForces : public SimTK::Force::Custom::Implementation {
 public:
  struct Weight {
    SimTK::MobilizedBodyIndex body;
    SimTK::Vec3 com;    // in the body frame
    SimTK::Vec3 force;  // m g, in Ground
  };
  PlantForces(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::Subsystem& forces, std::vector<Weight> weights,
              const ContactForce& contact, const ServoForce& servo, const RotorInertia* rotor)
      : matter_(matter), forces_(forces), weights_(std::move(weights)), contact_(contact), servo_(servo),
        rotor_(rotor) {}
  void realizeTopology(SimTK::State& s) const override { contact_.allocateStates(forces_, s); }
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<SimTK::Vec3>& p,
                 SimTK::Vector& mobility_forces) const override {
    if (!rotor_) {
      addAll(s, body_forces, p, mobility_forces);
      return;
    }
    body_.resize(body_forces.size());
    mobility_.resize(mobility_forces.size());
    body_.setToZero();
    mobility_.setToZero();
    addAll(s, body_, p, mobility_);
    rotor_->add(s, body_, mobility_);
    body_forces += body_;
    mobility_forces += mobility_;
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }

 private:
  void addAll(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<SimTK::Vec3>& p,
              SimTK::Vector& mobility_forces) const {
    for (const Weight& w : weights_) matter_.getMobilizedBody(w.body).applyForceToBodyPoint(s, w.com, w.force, body_forces);
    contact_.calcForce(s, body_forces, p, mobility_forces);
    servo_.add(s, mobility_forces);
  }
  const SimTK::SimbodyMatterSubsystem& matter_;
  const SimTK::Subsystem& forces_;
  std::vector<Weight> weights_;
  const ContactForce& contact_;
  const ServoForce& servo_;
  const RotorInertia* rotor_;
  mutable SimTK::Vector_<SimTK::SpatialVec> body_;
  mutable SimTK::Vector mobility_;
};

}  // namespace

struct SimbodyPlant::Impl {
  model::RobotModel model;  // the plant's own copy; its inertial values are superseded by `mass`, `com`
  PlantSetup setup;
  SimbodyPlantOptions options;
  Ground ground;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<SimTK::MobilizedBodyIndex> body_index;   // per model body
  std::vector<SimTK::MobilizedBodyIndex> joint_body;   // per model joint
  std::vector<double> mass;                            // per model body, as simulated (perturbed)
  std::vector<Eigen::Vector3d> com;                    // per model body, as simulated
  std::vector<ContactPoint> contacts;
  std::vector<ScheduledPush> pushes;
  std::vector<int> non_foot_bodies;
  int foot_body[2] = {-1, -1};
  Eigen::Isometry3d X_foot_sole[2];
  std::vector<int> joint_q, joint_u;                   // per model joint: its q and u index in the matter subsystem
  std::unique_ptr<ContactForce> contact_force;
  std::unique_ptr<ServoForce> servo;
  std::unique_ptr<RotorInertia> rotor;                 // null without reflected inertia
  Eigen::VectorXd reflected_inertia;                   // per joint [kg m^2]
  std::unique_ptr<SimTK::Integrator> integrator;
  std::unique_ptr<SimTK::TimeStepper> stepper;
  Eigen::VectorXd kp, kd;
  double start_base_height = 0;
  double wall_s = 0;
  double cycle_start_s = 0;  // simulated time of the last period boundary
  FallState fall;
  SensorPipeline sensors;  // noise, bias, IMU rate and latency over the truth of sampleTruth()
  double true_normal_force_n[2] = {0, 0};  // per foot, from the contact model (for phase-triggered pushes)
  FootSlipTracker slip;
  void trackSlip();

  Impl(const model::RobotModel& m, const SimbodyPlantOptions& o, const PlantSetup& s)
      : model(m), setup(s), options(o), ground(s.terrain, o), sensors(s.profile, m.nJoints(), o.gravity_mps2) {}
  const SimTK::State& state() const { return integrator->getState(); }
  void sampleTruth();  // the current state into sensors.truth()
  void startCycleIntegration();  // before each integration step; acts once per period, at its start
  void triggerPhasePushes();
};

void SimbodyPlant::Impl::trackSlip() {
  const double weight = matter.calcSystemMass(state()) * options.gravity_mps2;
  Eigen::Vector2d xy[2];
  for (int f = 0; f < 2; ++f) {
    const Eigen::Isometry3d X_WS = toIsometry(matter.getMobilizedBody(body_index[foot_body[f]]).getBodyTransform(state())) * X_foot_sole[f];
    xy[f] = X_WS.translation().head<2>();
  }
  slip.update(xy, true_normal_force_n, weight);
}

void SimbodyPlant::Impl::triggerPhasePushes() {
  const double t = state().getTime();
  const double weight = matter.calcSystemMass(state()) * options.gravity_mps2;
  bool changed = false;
  for (ScheduledPush& p : pushes) {
    if (p.phase == PushOptions::Phase::Any || std::isfinite(p.from_s) || t < p.armed_s - 1e-9) continue;
    if (supportPhaseHolds(p.phase, true_normal_force_n[0], true_normal_force_n[1], weight)) {
      p.from_s = t;
      p.until_s = t + p.duration_s;
      changed = true;
    }
  }
  // The push force lives outside the State, like the servo references (see writePositionReferences).
  if (changed) integrator->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
}

SimbodyPlant::SimbodyPlant(const model::RobotDescription& robot, const SimbodyPlantOptions& options,
                           const PlantSetup& setup)
    : impl_(std::make_unique<Impl>(robot.model, options, setup)) {
  Impl& I = *impl_;
  const model::RobotModel& model = I.model;
  const int left_sole_frame = robot.frames.left_sole, right_sole_frame = robot.frames.right_sole;
  I.body_index.resize(model.nBodies());
  I.joint_body.resize(model.nJoints());
  I.mass.resize(model.nBodies());
  I.com.resize(model.nBodies());
  // Model mismatch: one seeded draw per body, in body order, so a seed names one plant.
  const ModelMismatchOptions& mm = setup.profile.mismatch;
  Rng mismatch_rng(setup.profile.seed);
  for (int b = 0; b < model.nBodies(); ++b) {
    const model::Body& body = model.body(b);
    const double f_mass = 1 + mismatch_rng.symmetric(mm.mass_ratio);
    const Eigen::Vector3d f_com(1 + mismatch_rng.symmetric(mm.com_ratio), 1 + mismatch_rng.symmetric(mm.com_ratio),
                                1 + mismatch_rng.symmetric(mm.com_ratio));
    const double f_inertia = 1 + mismatch_rng.symmetric(mm.inertia_ratio);
    // Simbody wants the inertia about the body origin; a massless body gets a token mass so that the
    // mass matrix stays regular.
    double mass = body.mass * f_mass;
    Eigen::Matrix3d Ic = body.inertia_com_B * f_inertia;
    if (mass < 1e-6) {
      mass = 1e-6;
      Ic = 1e-9 * Eigen::Matrix3d::Identity();
    }
    I.mass[b] = mass;
    I.com[b] = body.com_B.cwiseProduct(f_com);
    const SimTK::Vec3 c = toVec3(I.com[b]);
    const SimTK::Inertia I_c(SimTK::SymMat33(Ic(0, 0), Ic(1, 0), Ic(1, 1), Ic(2, 0), Ic(2, 1), Ic(2, 2)));
    const SimTK::Body::Rigid rigid(SimTK::MassProperties(mass, c, I_c.shiftFromMassCenter(c, mass)));
    if (b == 0) {
      SimTK::MobilizedBody::Free base(I.matter.Ground(), SimTK::Transform(), rigid, SimTK::Transform());
      I.body_index[0] = base.getMobilizedBodyIndex();
      continue;
    }
    const model::Joint& joint = model.joint(body.joint);
    SimTK::MobilizedBody& parent = I.matter.updMobilizedBody(I.body_index[body.parent]);
    const SimTK::Transform X_PJ = toTransform(body.X_parent_joint);
    const SimTK::UnitVec3 axis(toVec3(joint.axis));
    if (joint.type == model::JointType::Prismatic) {
      const SimTK::Rotation R(axis, SimTK::XAxis);
      SimTK::MobilizedBody::Slider mb(parent, X_PJ * SimTK::Transform(R), rigid, SimTK::Transform(R));
      I.body_index[b] = mb.getMobilizedBodyIndex();
    } else {
      const SimTK::Rotation R(axis, SimTK::ZAxis);
      SimTK::MobilizedBody::Pin mb(parent, X_PJ * SimTK::Transform(R), rigid, SimTK::Transform(R));
      I.body_index[b] = mb.getMobilizedBodyIndex();
    }
    I.joint_body[body.joint] = I.body_index[b];
  }
  I.foot_body[0] = model.frame(left_sole_frame).body;
  I.foot_body[1] = model.frame(right_sole_frame).body;
  I.X_foot_sole[0] = model.frame(left_sole_frame).X_body_frame;
  I.X_foot_sole[1] = model.frame(right_sole_frame).X_body_frame;
  // Contact points: the corners of each foot's sole rectangle (robot.contact: declared in the robot
  // TOML or taken from the collision boxes of the sole links), at the rectangle's height.
  for (int f = 0; f < 2; ++f) {
    const model::SoleRectangle& r = robot.contact.sole[f];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p_S((k & 1) ? r.x_max : r.x_min, (k & 2) ? r.y_max : r.y_min, r.z);
      I.contacts.push_back({I.body_index[I.foot_body[f]], toVec3(I.X_foot_sole[f] * p_S), f});
    }
  }
  for (int b = 0; b < model.nBodies(); ++b)
    if (b != I.foot_body[0] && b != I.foot_body[1]) I.non_foot_bodies.push_back(b);
  // Scheduled pushes: on the named link's body (the base when unnamed), at its centre of mass.
  for (const PushOptions& p : setup.pushes) {
    const int b = pushBody(p, robot);
    const double a = p.direction_deg * kPi / 180;
    const double f = p.impulse_ns / p.duration_s;
    const bool by_phase = p.at_phase != PushOptions::Phase::Any;
    const double never = std::numeric_limits<double>::infinity();
    I.pushes.push_back({I.body_index[b], toVec3(I.com[b]), SimTK::Vec3(f * std::cos(a), f * std::sin(a), 0),
                        by_phase ? never : p.time_s, by_phase ? never : p.time_s + p.duration_s, p.at_phase, p.time_s,
                        p.duration_s, p.name});
  }

  // Servo gains from the robot TOML's groups; a joint in no group (or a group that sets none) gets the
  // default scaled by the robot's weight moment m g h_com.
  const double kp_default = options.servo_default_stiffness * robot.derived.mass_kg * options.gravity_mps2 *
                            robot.derived.com_height_m;
  const int n = model.nJoints();
  Eigen::VectorXd kp(n), kd(n), effort(n), coulomb = Eigen::VectorXd::Zero(n), viscous = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd bandwidth = Eigen::VectorXd::Zero(n);
  I.reflected_inertia = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    kp[j] = kp_default;
    kd[j] = options.servo_default_damping_s * kp_default;
    const int g = robot.joint_group.empty() ? -1 : robot.joint_group[j];
    if (g >= 0 && robot.groups[g].servo_kp > 0) {
      kp[j] = robot.groups[g].servo_kp;
      kd[j] = robot.groups[g].servo_kd;
    }
    if (g >= 0 && setup.profile.joint_friction) {
      coulomb[j] = robot.groups[g].friction_coulomb_nm;
      viscous[j] = robot.groups[g].friction_viscous_nms;
    }
    if (g >= 0 && setup.profile.reflected_inertia) I.reflected_inertia[j] = robot.groups[g].reflected_inertia_kgm2;
    if (g >= 0 && setup.profile.torque_bandwidth) bandwidth[j] = robot.groups[g].torque_bandwidth_hz;
    effort[j] = robot.effort_limits.size() == n ? robot.effort_limits[j] : model.joint(j).effort_limit;
  }
  I.kp = kp;
  I.kd = kd;
  I.contact_force = std::make_unique<ContactForce>(I.matter, I.contacts, I.ground, I.pushes);
  I.servo = std::make_unique<ServoForce>(I.matter, I.joint_q, I.joint_u, kp, kd, effort, coulomb, viscous, bandwidth);
  if (n > 0 && I.reflected_inertia.maxCoeff() > 0)
    I.rotor = std::make_unique<RotorInertia>(I.matter, I.joint_u, I.reflected_inertia);
  std::vector<PlantForces::Weight> weights;
  for (int b = 0; b < model.nBodies(); ++b)
    weights.push_back({I.body_index[b], toVec3(I.com[b]), SimTK::Vec3(0, 0, -I.mass[b] * options.gravity_mps2)});
  // The subsystem owns the implementation; contact, servo and rotor stay in Impl.
  SimTK::Force::Custom plant_forces(
      I.forces, new PlantForces(I.matter, I.forces, std::move(weights), *I.contact_force, *I.servo, I.rotor.get()));
  (void)plant_forces;
  I.system.realizeTopology();
  {
    SimTK::State s = I.system.getDefaultState();
    I.system.realizeModel(s);
    I.joint_q.resize(n);
    I.joint_u.resize(n);
    for (int j = 0; j < n; ++j) {
      const SimTK::MobilizedBody& mb = I.matter.getMobilizedBody(I.joint_body[j]);
      I.joint_q[j] = mb.getFirstQIndex(s);
      I.joint_u[j] = mb.getFirstUIndex(s);
    }
  }
  if (options.integrator == "runge-kutta-merson")
    I.integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(I.system);
  else if (options.integrator == "semi-explicit-euler")
    I.integrator = std::make_unique<SimTK::SemiExplicitEulerIntegrator>(I.system, options.fixed_step_s);
  else
    I.integrator = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(I.system);
  I.integrator->setAccuracy(options.accuracy);
  I.integrator->setMaximumStepSize(options.max_step_s);
  if (options.fixed_step_s > 0) I.integrator->setFixedStepSize(options.fixed_step_s);
  // Simbody's integrators otherwise may step past a report time and return an interpolated state there,
  // their advanced state (where the next step starts, with the references then written) being later.
  if (options.exact_reference_times) I.integrator->setAllowInterpolation(false);
  I.stepper = std::make_unique<SimTK::TimeStepper>(I.system, *I.integrator);
}

SimbodyPlant::~SimbodyPlant() = default;

void SimbodyPlant::reset(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s) {
  Impl& I = *impl_;
  SimTK::State state = I.system.getDefaultState();
  I.matter.getMobilizedBody(I.body_index[0]).setQToFitTransform(state, toTransform(X_WB));
  for (int j = 0; j < I.model.nJoints(); ++j) I.matter.getMobilizedBody(I.joint_body[j]).setOneQ(state, 0, s[j]);
  I.servo->setReference(s);
  I.stepper->initialize(state);
  if (I.rotor) {
    I.system.realize(I.state(), SimTK::Stage::Position);
    I.rotor->update(I.state());
    I.integrator->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  }
  I.start_base_height = X_WB.translation().z() - I.ground.height(X_WB.translation().x(), X_WB.translation().y());
  I.fall = FallState{};
  I.wall_s = 0;
  I.cycle_start_s = state.getTime();
  for (ScheduledPush& p : I.pushes)
    if (p.phase != PushOptions::Phase::Any) p.from_s = p.until_s = std::numeric_limits<double>::infinity();
  I.sampleTruth();
  I.sensors.restart();
  I.slip.reset();
  I.trackSlip();
}

int SimbodyPlant::nJoints() const { return impl_->model.nJoints(); }
double SimbodyPlant::periodSeconds() const { return impl_->options.period_s; }
double SimbodyPlant::time() const { return impl_->state().getTime(); }
double SimbodyPlant::integrationWallSeconds() const { return impl_->wall_s; }
int SimbodyPlant::nContactPoints() const { return static_cast<int>(impl_->contacts.size()); }
const SimbodyPlant::FallState& SimbodyPlant::fallState() const { return impl_->fall; }
const Eigen::VectorXd& SimbodyPlant::servoKp() const { return impl_->kp; }
const Eigen::VectorXd& SimbodyPlant::servoKd() const { return impl_->kd; }

std::string SimbodyPlant::describe() const {
  return fmt::format("Simbody plant: {} bodies, {} joints, {} contact points, {} integrator, {}, profile {}",
                     impl_->model.nBodies(), nJoints(), nContactPoints(), impl_->options.integrator,
                     impl_->options.fixed_step_s > 0 ? fmt::format("fixed step {} s", impl_->options.fixed_step_s)
                                                     : fmt::format("accuracy {}", impl_->options.accuracy),
                     impl_->setup.profile.name);
}

Eigen::Vector3d SimbodyPlant::trueComVelocity() const {
  impl_->system.realize(impl_->state(), SimTK::Stage::Velocity);
  return toEigen(impl_->matter.calcSystemMassCenterVelocityInGround(impl_->state()));
}
long SimbodyPlant::integratorStepsAttempted() const { return impl_->integrator->getNumStepsAttempted(); }
long SimbodyPlant::integratorStepsTaken() const { return impl_->integrator->getNumStepsTaken(); }
const SimbodyPlant::FootSlip& SimbodyPlant::footSlip() const { return impl_->slip.slip(); }
long SimbodyPlant::integratorRealizations() const { return impl_->integrator->getNumRealizations(); }
const Eigen::VectorXd& SimbodyPlant::reflectedInertia() const { return impl_->reflected_inertia; }
Eigen::VectorXd SimbodyPlant::trueJointAccelerations() const {
  const Impl& I = *impl_;
  I.system.realize(I.state(), SimTK::Stage::Acceleration);
  const SimTK::Vector& udot = I.matter.getUDot(I.state());
  Eigen::VectorXd a(nJoints());
  for (int j = 0; j < nJoints(); ++j) a[j] = udot[I.joint_u[j]];
  return a;
}
double SimbodyPlant::plantMass() const { return impl_->matter.calcSystemMass(impl_->state()); }
double SimbodyPlant::groundHeight(double x, double y) const { return impl_->ground.height(x, y); }
const PlantSetup& SimbodyPlant::setup() const { return impl_->setup; }

Eigen::Isometry3d SimbodyPlant::trueBasePose() const {
  return toIsometry(impl_->matter.getMobilizedBody(impl_->body_index[0]).getBodyTransform(impl_->state()));
}

// The truth the sensors see: joints, the foot wrenches from the contact model, the base's motion.
void SimbodyPlant::Impl::sampleTruth() {
  const SimTK::State& s = state();
  system.realize(s, SimTK::Stage::Acceleration);
  SensorTruth& t = sensors.truth();
  t.time_s = s.getTime();
  for (int j = 0; j < model.nJoints(); ++j) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(joint_body[j]);
    t.joint_positions[j] = mb.getOneQ(s, 0);
    t.joint_velocities[j] = mb.getOneU(s, 0);
  }
  // Foot wrenches, as a six-axis sensor at the sole would measure them.
  for (int f = 0; f < 2; ++f) {
    const SimTK::MobilizedBody& foot = matter.getMobilizedBody(body_index[foot_body[f]]);
    const Eigen::Isometry3d X_WS = toIsometry(foot.getBodyTransform(s)) * X_foot_sole[f];
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const ContactPoint& c = contacts[i];
      if (c.foot != f) continue;
      const SimTK::Vec3 pt = foot.findStationLocationInGround(s, c.station);
      const Eigen::Vector3d F = toEigen(contact_force->pointForce(s, i));
      force += F;
      torque += (toEigen(pt) - X_WS.translation()).cross(F);
    }
    true_normal_force_n[f] = force.z();
    io::Wrench& w = t.sole_wrench_S[f];
    w.head<3>() = X_WS.linear().transpose() * force;
    w.tail<3>() = X_WS.linear().transpose() * torque;
  }
  const SimTK::MobilizedBody& base = matter.getMobilizedBody(body_index[0]);
  t.X_WB = toIsometry(base.getBodyTransform(s));
  t.angular_velocity_W = toEigen(base.getBodyAngularVelocity(s));
  t.origin_acceleration_W = toEigen(base.getBodyOriginAcceleration(s));
}

bool SimbodyPlant::read(io::RobotMeasurement& m) {
  impl_->sensors.read(m);
  return true;
}

bool SimbodyPlant::writeTorqueCommand(const io::JointTorqueCommand& command) {
  if (!command.isValid(nJoints())) return false;
  impl_->servo->setTorqueCommand(command, impl_->integrator->getAdvancedState().getTime());
  // As for position references: the cached forces are those of the old command.
  impl_->integrator->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  return true;
}

bool SimbodyPlant::writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) {
  if (q_ref.size() != nJoints() || !q_ref.allFinite()) return false;
  impl_->servo->setReference(q_ref);
  // The references live outside the State, so the integrator's advanced state still caches the servo
  // torques of the old ones, and its next step would start from those derivatives (measured in
  // SimbodyPlant.FirstStepUsesTheNewReferences). Dropping the cached forces makes it recompute them.
  impl_->integrator->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  return true;
}

std::vector<SimbodyPlant::AppliedPush> SimbodyPlant::appliedPushes() const {
  std::vector<AppliedPush> out;
  for (const ScheduledPush& p : impl_->pushes)
    if (std::isfinite(p.from_s) && p.from_s <= time() + 1e-9) out.push_back({p.name, p.from_s});
  return out;
}

void SimbodyPlant::push(const Eigen::Vector3d& force_W, double duration_s) {
  impl_->contact_force->setPush(toVec3(force_W), time(), time() + duration_s);
}

void SimbodyPlant::Impl::startCycleIntegration() {
  // The armature matrix is refreshed once per period, before its first step: later in the period the
  // state has left the boundary (integrateWithinPeriod ran), and it stays as it was.
  if (state().getTime() > cycle_start_s) return;
  if (rotor) {
    rotor->update(state());  // realized to Acceleration by the last step or sample
    integrator->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
  }
}

double SimbodyPlant::cycleStartTime() const { return impl_->cycle_start_s; }
bool SimbodyPlant::hasFallen() const { return impl_->fall.fallen; }

void SimbodyPlant::integrateWithinPeriod(double t_s) {
  Impl& I = *impl_;
  // Never past the period's end: the boundary and its sensor sample belong to waitForNextCycle().
  const double t = std::min(t_s, I.cycle_start_s + I.options.period_s);
  if (!(t > I.state().getTime())) return;
  const auto t0 = std::chrono::steady_clock::now();
  I.startCycleIntegration();
  I.stepper->stepTo(t);
  I.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void SimbodyPlant::waitForNextCycle() {
  Impl& I = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  I.startCycleIntegration();
  // The period's end from its start (not from the state's time: integrateWithinPeriod may have moved it).
  const double t_end = I.cycle_start_s + I.options.period_s;
  if (t_end > I.state().getTime()) I.stepper->stepTo(t_end);
  I.cycle_start_s = I.state().getTime();
  I.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  I.sampleTruth();
  I.sensors.sample();
  I.trackSlip();
  I.triggerPhasePushes();
  if (I.fall.fallen) return;
  const SimTK::State& s = I.state();
  const SimTK::Vec3 base_p = I.matter.getMobilizedBody(I.body_index[0]).getBodyOriginLocation(s);
  const double z = base_p[2] - I.ground.height(base_p[0], base_p[1]);
  if (z < I.options.fall_height_ratio * I.start_base_height) {
    I.fall = {true, s.getTime(), fmt::format("base height {:.3f} m < {:.0f}% of {:.3f} m", z,
                                             100 * I.options.fall_height_ratio, I.start_base_height)};
    return;
  }
  for (int b : I.non_foot_bodies) {
    const SimTK::MobilizedBody& mb = I.matter.getMobilizedBody(I.body_index[b]);
    const SimTK::Vec3 po = mb.getBodyOriginLocation(s), pc = mb.findStationLocationInGround(s, toVec3(I.com[b]));
    const double zo = po[2] - I.ground.height(po[0], po[1]), zc = pc[2] - I.ground.height(pc[0], pc[1]);
    if (std::min(zo, zc) < I.options.body_ground_clearance_m) {
      I.fall = {true, s.getTime(), fmt::format("body '{}' touches the ground", I.model.body(b).name)};
      return;
    }
  }
}

}  // namespace telewalk::sim
