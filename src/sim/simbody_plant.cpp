#include "sim/simbody_plant.hpp"

#include <Simbody.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "io/config.hpp"

namespace telewalk::sim {

SimbodyPlantOptions SimbodyPlantOptions::fromConfig(const io::ConfigTable& t) {
  using io::Range;
  for (const char* k : {"servo_kp", "servo_kd", "servo_gains"})
    if (t.has(k))
      t.fail(k, "servo gains belong to the robot: remove them here and set servo_kp / servo_kd in the robot TOML's "
                "[joint_groups.*] tables (joints in no group get servo_default_stiffness * m g h_com)");
  t.rejectUnknownKeys({"period_s", "integrator", "accuracy", "max_step_s", "gravity_mps2", "contact_stiffness_npm",
                       "contact_damping_nspm", "friction_coefficient", "friction_transition_mps",
                       "servo_default_stiffness", "servo_default_damping_s", "fall_height_ratio",
                       "body_ground_clearance_m"});
  SimbodyPlantOptions o;
  o.period_s = t.getDouble("period_s", o.period_s, Range{1e-4, 0.1});
  o.integrator = t.getChoice("integrator", o.integrator, {"semi-explicit-euler2", "runge-kutta-merson"});
  o.accuracy = t.getDouble("accuracy", o.accuracy, Range{1e-8, 0.1});
  o.max_step_s = t.getDouble("max_step_s", o.max_step_s, Range{1e-6, 0.01});
  o.gravity_mps2 = t.getDouble("gravity_mps2", o.gravity_mps2, Range{0, 30});
  o.contact_stiffness_npm = t.getDouble("contact_stiffness_npm", o.contact_stiffness_npm, Range{1e2, 1e8});
  o.contact_damping_nspm = t.getDouble("contact_damping_nspm", o.contact_damping_nspm, Range::nonNegative());
  o.friction_coefficient = t.getDouble("friction_coefficient", o.friction_coefficient, Range{0, 5});
  o.friction_transition_mps = t.getDouble("friction_transition_mps", o.friction_transition_mps, Range{1e-4, 1});
  o.servo_default_stiffness = t.getDouble("servo_default_stiffness", o.servo_default_stiffness, Range{0.0, 1e3, true, false});
  o.servo_default_damping_s = t.getDouble("servo_default_damping_s", o.servo_default_damping_s, Range{0.0, 1.0});
  o.fall_height_ratio = t.getDouble("fall_height_ratio", o.fall_height_ratio, Range::open(0, 1));
  o.body_ground_clearance_m = t.getDouble("body_ground_clearance_m", o.body_ground_clearance_m, Range{0, 0.5});
  if (o.max_step_s > o.period_s) t.fail("max_step_s", "must not exceed period_s");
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

// Force of the ground on a point at p moving with v: a linear spring-damper along z (pushing only)
// and regularised Coulomb friction in the plane.
SimTK::Vec3 groundForce(const SimTK::Vec3& p, const SimTK::Vec3& v, const SimbodyPlantOptions& o) {
  if (p[2] >= 0) return SimTK::Vec3(0);
  const double fn = std::max(0.0, o.contact_stiffness_npm * (-p[2]) - o.contact_damping_nspm * v[2]);
  const double vt = std::sqrt(v[0] * v[0] + v[1] * v[1]);
  const double scale = o.friction_coefficient * fn / std::max(vt, 1e-12) * std::min(1.0, vt / o.friction_transition_mps);
  return {-scale * v[0], -scale * v[1], fn};
}

class ContactForce : public SimTK::Force::Custom::Implementation {
 public:
  ContactForce(const SimTK::SimbodyMatterSubsystem& matter, const std::vector<ContactPoint>& points,
               const SimbodyPlantOptions& o)
      : matter_(matter), points_(points), o_(o) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces, SimTK::Vector_<SimTK::Vec3>&,
                 SimTK::Vector&) const override {
    for (const ContactPoint& c : points_) {
      const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(c.body);
      const SimTK::Vec3 p = mb.findStationLocationInGround(s, c.station);
      if (p[2] >= 0) continue;
      const SimTK::Vec3 v = mb.findStationVelocityInGround(s, c.station);
      mb.applyForceToBodyPoint(s, c.station, groundForce(p, v, o_), body_forces);
    }
    if (push_until_ > s.getTime() && push_from_ <= s.getTime())
      matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(1)).applyForceToBodyPoint(s, SimTK::Vec3(0), push_, body_forces);
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  void setPush(const SimTK::Vec3& f, double from, double until) {
    push_ = f;
    push_from_ = from;
    push_until_ = until;
  }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  const std::vector<ContactPoint>& points_;
  const SimbodyPlantOptions& o_;
  SimTK::Vec3 push_{0};
  double push_from_ = 0, push_until_ = -1;
};

// Joint position servos: tau = clamp(kp (q_ref - q) - kd q_dot, +-effort). The references live here
// (not in the State) so that changing them does not restart the integrator.
class ServoForce : public SimTK::Force::Custom::Implementation {
 public:
  ServoForce(const SimTK::SimbodyMatterSubsystem& matter, const std::vector<SimTK::MobilizedBodyIndex>& joint_body,
             Eigen::VectorXd kp, Eigen::VectorXd kd, Eigen::VectorXd effort)
      : matter_(matter), joint_body_(joint_body), kp_(std::move(kp)), kd_(std::move(kd)), effort_(std::move(effort)),
        q_ref_(Eigen::VectorXd::Zero(kp_.size())) {}
  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<SimTK::Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    for (std::size_t j = 0; j < joint_body_.size(); ++j) {
      const SimTK::MobilizedBody& mb = matter_.getMobilizedBody(joint_body_[j]);
      const int k = static_cast<int>(j);
      const double tau = kp_[k] * (q_ref_[k] - mb.getOneQ(s, 0)) - kd_[k] * mb.getOneU(s, 0);
      mb.applyOneMobilityForce(s, 0, std::clamp(tau, -effort_[k], effort_[k]), mobility_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  Eigen::VectorXd& reference() { return q_ref_; }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  const std::vector<SimTK::MobilizedBodyIndex>& joint_body_;
  Eigen::VectorXd kp_, kd_, effort_;
  Eigen::VectorXd q_ref_;
};

}  // namespace

struct SimbodyPlant::Impl {
  const model::RobotModel& model;
  SimbodyPlantOptions options;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<SimTK::MobilizedBodyIndex> body_index;   // per model body
  std::vector<SimTK::MobilizedBodyIndex> joint_body;   // per model joint
  std::vector<ContactPoint> contacts;
  std::vector<int> non_foot_bodies;
  int foot_body[2] = {-1, -1};
  Eigen::Isometry3d X_foot_sole[2];
  ContactForce* contact_force = nullptr;
  ServoForce* servo = nullptr;
  std::unique_ptr<SimTK::Integrator> integrator;
  std::unique_ptr<SimTK::TimeStepper> stepper;
  Eigen::VectorXd kp, kd;
  double start_base_height = 0;
  double wall_s = 0;
  FallState fall;

  explicit Impl(const model::RobotModel& m, const SimbodyPlantOptions& o) : model(m), options(o) {}
  const SimTK::State& state() const { return integrator->getState(); }
};

SimbodyPlant::SimbodyPlant(const model::RobotDescription& robot, const SimbodyPlantOptions& options)
    : impl_(std::make_unique<Impl>(robot.model, options)) {
  const model::RobotModel& model = robot.model;
  const int left_sole_frame = robot.frames.left_sole, right_sole_frame = robot.frames.right_sole;
  Impl& I = *impl_;
  SimTK::Force::UniformGravity gravity(I.forces, I.matter, SimTK::Vec3(0, 0, -options.gravity_mps2));
  (void)gravity;
  I.body_index.resize(model.nBodies());
  I.joint_body.resize(model.nJoints());
  for (int b = 0; b < model.nBodies(); ++b) {
    const model::Body& body = model.body(b);
    // Simbody wants the inertia about the body origin; a massless body gets a token mass so that the
    // mass matrix stays regular.
    double mass = body.mass;
    Eigen::Matrix3d Ic = body.inertia_com_B;
    if (mass < 1e-6) {
      mass = 1e-6;
      Ic = 1e-9 * Eigen::Matrix3d::Identity();
    }
    const SimTK::Vec3 c = toVec3(body.com_B);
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

  // Servo gains from the robot TOML's groups; a joint in no group (or a group that sets none) gets the
  // default scaled by the robot's weight moment m g h_com.
  const double kp_default = options.servo_default_stiffness * robot.derived.mass_kg * options.gravity_mps2 *
                            robot.derived.com_height_m;
  Eigen::VectorXd kp(model.nJoints()), kd(model.nJoints()), effort(model.nJoints());
  for (int j = 0; j < model.nJoints(); ++j) {
    kp[j] = kp_default;
    kd[j] = options.servo_default_damping_s * kp_default;
    const int g = robot.joint_group.empty() ? -1 : robot.joint_group[j];
    if (g >= 0 && robot.groups[g].servo_kp > 0) {
      kp[j] = robot.groups[g].servo_kp;
      kd[j] = robot.groups[g].servo_kd;
    }
    effort[j] = robot.effort_limits.size() == model.nJoints() ? robot.effort_limits[j] : model.joint(j).effort_limit;
  }
  I.kp = kp;
  I.kd = kd;
  auto* contact = new ContactForce(I.matter, I.contacts, I.options);
  SimTK::Force::Custom contact_force(I.forces, contact);  // the subsystem owns the implementation
  I.contact_force = contact;
  auto* servo = new ServoForce(I.matter, I.joint_body, kp, kd, effort);
  SimTK::Force::Custom servo_force(I.forces, servo);
  I.servo = servo;
  I.system.realizeTopology();
  if (options.integrator == "runge-kutta-merson")
    I.integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(I.system);
  else
    I.integrator = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(I.system);
  I.integrator->setAccuracy(options.accuracy);
  I.integrator->setMaximumStepSize(options.max_step_s);
  I.stepper = std::make_unique<SimTK::TimeStepper>(I.system, *I.integrator);
}

SimbodyPlant::~SimbodyPlant() = default;

void SimbodyPlant::reset(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s) {
  Impl& I = *impl_;
  SimTK::State state = I.system.getDefaultState();
  I.matter.getMobilizedBody(I.body_index[0]).setQToFitTransform(state, toTransform(X_WB));
  for (int j = 0; j < I.model.nJoints(); ++j) I.matter.getMobilizedBody(I.joint_body[j]).setOneQ(state, 0, s[j]);
  I.servo->reference() = s;
  I.stepper->initialize(state);
  I.start_base_height = X_WB.translation().z();
  I.fall = FallState{};
  I.wall_s = 0;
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
  return fmt::format("Simbody plant: {} bodies, {} joints, {} contact points, {} integrator, accuracy {}",
                     impl_->model.nBodies(), nJoints(), nContactPoints(), impl_->options.integrator,
                     impl_->options.accuracy);
}

Eigen::Isometry3d SimbodyPlant::trueBasePose() const {
  return toIsometry(impl_->matter.getMobilizedBody(impl_->body_index[0]).getBodyTransform(impl_->state()));
}

bool SimbodyPlant::read(io::RobotMeasurement& m) {
  const Impl& I = *impl_;
  const SimTK::State& s = I.state();
  I.system.realize(s, SimTK::Stage::Velocity);
  m.time_s = s.getTime();
  for (int j = 0; j < I.model.nJoints(); ++j) {
    const SimTK::MobilizedBody& mb = I.matter.getMobilizedBody(I.joint_body[j]);
    m.joint_positions[j] = mb.getOneQ(s, 0);
    m.joint_velocities[j] = mb.getOneU(s, 0);
  }
  // Foot wrenches, as a six-axis sensor at the sole would measure them.
  io::Wrench* out[2] = {&m.left_foot_wrench, &m.right_foot_wrench};
  for (int f = 0; f < 2; ++f) {
    const SimTK::MobilizedBody& foot = I.matter.getMobilizedBody(I.body_index[I.foot_body[f]]);
    const Eigen::Isometry3d X_WS = toIsometry(foot.getBodyTransform(s)) * I.X_foot_sole[f];
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    for (const ContactPoint& c : I.contacts) {
      if (c.foot != f) continue;
      const SimTK::Vec3 p = foot.findStationLocationInGround(s, c.station);
      const Eigen::Vector3d F = toEigen(groundForce(p, foot.findStationVelocityInGround(s, c.station), I.options));
      force += F;
      torque += (toEigen(p) - X_WS.translation()).cross(F);
    }
    out[f]->head<3>() = X_WS.linear().transpose() * force;
    out[f]->tail<3>() = X_WS.linear().transpose() * torque;
  }
  m.has_ground_truth = true;
  m.true_X_WB = trueBasePose();
  return true;
}

bool SimbodyPlant::writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) {
  if (q_ref.size() != nJoints() || !q_ref.allFinite()) return false;
  impl_->servo->reference() = q_ref;
  return true;
}

void SimbodyPlant::push(const Eigen::Vector3d& force_W, double duration_s) {
  impl_->contact_force->setPush(toVec3(force_W), time(), time() + duration_s);
}

void SimbodyPlant::waitForNextCycle() {
  Impl& I = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  I.stepper->stepTo(I.state().getTime() + I.options.period_s);
  I.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (I.fall.fallen) return;
  const SimTK::State& s = I.state();
  const double z = I.matter.getMobilizedBody(I.body_index[0]).getBodyOriginLocation(s)[2];
  if (z < I.options.fall_height_ratio * I.start_base_height) {
    I.fall = {true, s.getTime(), fmt::format("base height {:.3f} m < {:.0f}% of {:.3f} m", z,
                                             100 * I.options.fall_height_ratio, I.start_base_height)};
    return;
  }
  for (int b : I.non_foot_bodies) {
    const SimTK::MobilizedBody& mb = I.matter.getMobilizedBody(I.body_index[b]);
    const double zo = mb.getBodyOriginLocation(s)[2];
    const double zc = mb.findStationLocationInGround(s, toVec3(I.model.body(b).com_B))[2];
    if (std::min(zo, zc) < I.options.body_ground_clearance_m) {
      I.fall = {true, s.getTime(), fmt::format("body '{}' touches the ground", I.model.body(b).name)};
      return;
    }
  }
}

}  // namespace telewalk::sim
