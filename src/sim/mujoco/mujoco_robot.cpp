#include "sim/mujoco/mujoco_robot.hpp"

#include <fmt/format.h>
#include <mujoco/mujoco.h>
#include <tinyxml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/config.hpp"
#include "sim/cycle_timing.hpp"
#include "sim/plant_truth.hpp"
#include "sim/sensor_pipeline.hpp"

namespace telewalk::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
// The Simbody plant's joint friction law: Coulomb smoothed over this band, plus viscous.
constexpr double kFrictionBand_radps = 0.1;
// Names of what modelText adds, so that nothing of the robot's URDF can collide with them.
constexpr const char* kWorldLink = "world";
constexpr const char* kFloatingJoint = "telewalk_floating_base";
// MuJoCo geom group of the ground's boxes (the robot's spheres: 0).
constexpr int kGroundGroup = 1;
// The floor: a box whose top face is the plane z = 0 of W.
constexpr double kFloorHalfSize_m = 50.0, kFloorHalfThickness_m = 0.5;

std::string vec3Text(const Eigen::Vector3d& v) { return fmt::format("{:.17g} {:.17g} {:.17g}", v.x(), v.y(), v.z()); }

// URDF origins are xyz + rpy with R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d parseOrigin(const TiXmlElement* origin) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (!origin) return X;
  const auto read3 = [](const char* text) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    if (text) {
      std::istringstream in(text);
      in >> v.x() >> v.y() >> v.z();
    }
    return v;
  };
  const Eigen::Vector3d xyz = read3(origin->Attribute("xyz")), rpy = read3(origin->Attribute("rpy"));
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

void setOrigin(TiXmlElement& origin, const Eigen::Isometry3d& X) {
  const Eigen::Vector3d ypr = X.linear().eulerAngles(2, 1, 0);  // R = Rz(a0) Ry(a1) Rx(a2)
  origin.SetAttribute("xyz", vec3Text(X.translation()));
  origin.SetAttribute("rpy", vec3Text(Eigen::Vector3d(ypr[2], ypr[1], ypr[0])));
}

void writeOrigin(TiXmlElement* joint, const Eigen::Isometry3d& X) {
  TiXmlElement* origin = joint->FirstChildElement("origin");
  if (!origin) {
    TiXmlElement fresh("origin");
    origin = joint->InsertEndChild(fresh)->ToElement();
  }
  setOrigin(*origin, X);
}

// One box of the ground on the world link: its top face centred at u along the horizontal direction
// `yaw` [rad] (and at height z), `length` long along that direction and pitched up by `pitch` [rad]
// about the lateral axis, kFloorHalfSize_m either side across it, 2 kFloorHalfThickness_m thick.
void addGroundBox(TiXmlElement& world, double yaw, double u, double z, double length, double pitch) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  const Eigen::Vector3d top_W(u * std::cos(yaw), u * std::sin(yaw), z);
  X.translation() = top_W - X.linear() * Eigen::Vector3d(0, 0, kFloorHalfThickness_m);
  TiXmlElement collision("collision"), origin("origin"), geometry("geometry"), box("box");
  setOrigin(origin, X);
  box.SetAttribute("size", fmt::format("{:.17g} {} {}", length, 2 * kFloorHalfSize_m, 2 * kFloorHalfThickness_m));
  geometry.InsertEndChild(box);
  collision.InsertEndChild(origin);
  collision.InsertEndChild(geometry);
  world.InsertEndChild(collision);
}

// The terrain of TerrainOptions as boxes: flat up to the slope's or step's start, then a box pitched at
// the slope or raised by the step (its top face meets the flat one at the start line).
void addGround(TiXmlElement& world, const TerrainOptions& t) {
  constexpr double L = kFloorHalfSize_m, kDegToRad = kPi / 180;
  if (t.slope_deg != 0) {
    const double a = t.slope_direction_deg * kDegToRad, s = t.slope_start_m, th = t.slope_deg * kDegToRad;
    addGroundBox(world, a, 0.5 * (s - L), 0, L + s, 0);
    addGroundBox(world, a, s + 0.5 * L * std::cos(th), 0.5 * L * std::sin(th), L, th);
  } else if (t.step_height_m != 0) {
    const double a = t.step_direction_deg * kDegToRad, d = t.step_distance_m;
    addGroundBox(world, a, 0.5 * (d - L), 0, L + d, 0);
    addGroundBox(world, a, 0.5 * (d + L), t.step_height_m, L - d, 0);
  } else {
    addGroundBox(world, 0, 0, 0, 2 * L, 0);
  }
}

void addSphereCollision(TiXmlElement* link, const Eigen::Vector3d& p, double radius) {
  TiXmlElement collision("collision"), origin("origin"), geometry("geometry"), sphere("sphere");
  origin.SetAttribute("xyz", vec3Text(p));
  sphere.SetDoubleAttribute("radius", radius);
  geometry.InsertEndChild(sphere);
  collision.InsertEndChild(origin);
  collision.InsertEndChild(geometry);
  link->InsertEndChild(collision);
}

TiXmlElement* findByName(TiXmlElement* root, const char* tag, const std::string& name) {
  for (TiXmlElement* e = root->FirstChildElement(tag); e; e = e->NextSiblingElement(tag))
    if (const char* n = e->Attribute("name"); n && name == n) return e;
  return nullptr;
}

// MuJoCo's warnings otherwise go to MUJOCO_LOG.TXT in the working directory (the source tree, under
// ctest). The ones that matter (an unstable simulation) are read from mjData::warning instead (checkFall).
void quietWarning(const char*) {}

// MuJoCo's compile errors, at the robot TOML's [robot] urdf key (line read again, error path only).
[[noreturn]] void failAtUrdfKey(const model::RobotDescription& robot, const std::string& why) {
  if (!robot.toml_path.empty()) {
    const io::ConfigFile file = io::ConfigFile::load(robot.toml_path);
    file.root().table("robot").fail("urdf", why);
  }
  throw io::ConfigError("", 0, 0, "robot.urdf", why);
}

// A contact table MuJoCo cannot represent, at the robot TOML's [contact] key of that foot (or the table,
// when the rectangles came from the URDF's collision boxes).
[[noreturn]] void failAtContact(const model::RobotDescription& robot, int foot, const std::string& why) {
  const char* key = foot == 0 ? "left_sole_x" : "right_sole_x";
  if (!robot.toml_path.empty()) {
    const io::ConfigFile file = io::ConfigFile::load(robot.toml_path);
    if (const auto contact = file.root().optionalTable("contact"); contact && contact->has(key)) contact->fail(key, why);
    throw io::ConfigError(robot.toml_path.string(), 0, 0, "contact", why);
  }
  throw io::ConfigError("", 0, 0, "contact", why);
}

}  // namespace

std::vector<std::string> MujocoOptions::configKeys() {
  return {"timestep_s", "integrator", "cone", "solref", "solimp", "sole_sphere_radius_m", "solver_iterations"};
}

MujocoOptions MujocoOptions::fromConfig(const io::ConfigTable& t, double period_s) {
  using io::Range;
  t.rejectUnknownKeys(configKeys());
  MujocoOptions o;
  o.timestep_s = t.getDouble("timestep_s", o.timestep_s, Range{1e-5, 0.01});
  const double steps = period_s / o.timestep_s;
  if (std::abs(steps - std::round(steps)) > 1e-6)
    t.fail("timestep_s", fmt::format("period_s ({}) must be a whole multiple of it, got {} steps per period", period_s, steps));
  o.integrator = t.getChoice("integrator", o.integrator, {"euler", "implicit", "rk4"});
  o.cone = t.getChoice("cone", o.cone, {"pyramidal", "elliptic"});
  if (t.has("solref")) {
    const std::vector<double> r = t.getDoubleArray("solref", 2, Range::positive());
    o.solref_timeconst_s = r[0];
    o.solref_dampratio = r[1];
    // MuJoCo's stability rule for the soft constraint: a time constant of at least two steps.
    if (o.solref_timeconst_s < 2 * o.timestep_s)
      t.fail("solref", fmt::format("time constant {} s: expected >= 2 timestep_s = {} s (MuJoCo's contact is unstable "
                                   "below)", o.solref_timeconst_s, 2 * o.timestep_s));
  }
  if (t.has("solimp")) {
    const std::vector<double> i = t.getDoubleArray("solimp", 3, Range::positive());
    if (!(i[0] < 1 && i[1] < 1 && i[0] <= i[1]))
      t.fail("solimp", fmt::format("expected 0 < d_min <= d_max < 1 and width > 0, got [{}, {}, {}]", i[0], i[1], i[2]));
    o.solimp_dmin = i[0];
    o.solimp_dmax = i[1];
    o.solimp_width_m = i[2];
  }
  o.sole_sphere_radius_m = t.getDouble("sole_sphere_radius_m", o.sole_sphere_radius_m, Range{1e-4, 0.05});
  o.solver_iterations = static_cast<int>(t.getInt("solver_iterations", o.solver_iterations, Range{1, 1000}));
  return o;
}

std::string MujocoRobot::modelText(const model::RobotDescription& robot, const MujocoOptions& options,
                                   const PlantSetup& setup) {
  std::ifstream in(robot.urdf_path);
  std::stringstream text;
  text << in.rdbuf();
  TiXmlDocument doc;
  doc.Parse(text.str().c_str());
  if (doc.Error()) failAtUrdfKey(robot, fmt::format("{}: {} (line {})", robot.urdf_path.string(), doc.ErrorDesc(), doc.ErrorRow()));
  TiXmlElement* urdf = doc.RootElement();
  const model::RobotModel& model = robot.model;
  if (findByName(urdf, "link", kWorldLink))
    failAtUrdfKey(robot, fmt::format("{}: a link named '{}' exists; the MuJoCo robot adds its own world link and a "
                                     "floating joint (remove the robot's world link)", robot.urdf_path.string(), kWorldLink));
  // The URDF's own collision shapes go: only the soles (and the floor) take part in contact, as in the
  // Simbody plant. Its <mujoco> element, if any, is replaced by this one.
  for (TiXmlElement* link = urdf->FirstChildElement("link"); link; link = link->NextSiblingElement("link"))
    while (TiXmlElement* c = link->FirstChildElement("collision")) link->RemoveChild(c);
  while (TiXmlElement* m = urdf->FirstChildElement("mujoco")) urdf->RemoveChild(m);
  // Locked joints: fixed at their locked values (the value folded into the joint's origin), so MuJoCo's
  // fusestatic merges them into their parents, as the project's model does.
  for (TiXmlElement* joint = urdf->FirstChildElement("joint"); joint; joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    const char* type = joint->Attribute("type");
    if (!name || !type || std::string(type) == "fixed" || model.findJoint(name) >= 0) continue;
    const auto locked = model.lockedJoints().find(name);
    const double value = locked == model.lockedJoints().end() ? 0.0 : locked->second;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
    if (const TiXmlElement* a = joint->FirstChildElement("axis"); a && a->Attribute("xyz")) {
      std::istringstream axis_in(a->Attribute("xyz"));
      axis_in >> axis.x() >> axis.y() >> axis.z();
      axis.normalize();
    }
    Eigen::Isometry3d X = parseOrigin(joint->FirstChildElement("origin"));
    if (std::string(type) == "prismatic") X.translate(value * axis);
    else X.rotate(Eigen::AngleAxisd(value, axis));
    writeOrigin(joint, X);
    joint->SetAttribute("type", "fixed");
  }
  // The sole contact: a sphere at each corner of each sole rectangle, on the foot's link, its lowest
  // point on the rectangle's plane (the Simbody plant's contact points).
  const int sole_frames[2] = {robot.frames.left_sole, robot.frames.right_sole};
  for (int f = 0; f < 2; ++f) {
    // Spheres wider than the rectangle would overlap and make the sole a different shape: refused.
    const model::SoleRectangle& r = robot.contact.sole[f];
    const double d = 2 * options.sole_sphere_radius_m;
    if (r.x_max - r.x_min < d || r.y_max - r.y_min < d)
      failAtContact(robot, f, fmt::format("the {} sole rectangle ({:.4f} x {:.4f} m) is smaller than MuJoCo's corner "
                                          "spheres ({} m across): [sim.mujoco] sole_sphere_radius_m must be below half "
                                          "its sides", f == 0 ? "left" : "right", r.x_max - r.x_min, r.y_max - r.y_min, d));
    const model::Frame& sole = model.frame(sole_frames[f]);
    const std::string& link_name = model.body(sole.body).name;
    TiXmlElement* link = findByName(urdf, "link", link_name);
    if (!link)
      failAtUrdfKey(robot, fmt::format("{}: foot link '{}' not found", robot.urdf_path.string(), link_name));
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p_S((k & 1) ? r.x_max : r.x_min, (k & 2) ? r.y_max : r.y_min, r.z + options.sole_sphere_radius_m);
      addSphereCollision(link, sole.X_body_frame * p_S, options.sole_sphere_radius_m);
    }
  }
  // World link (with the floor) and the floating joint first: MuJoCo's URDF reader takes the first
  // link as the world body.
  TiXmlElement mujoco("mujoco"), compiler("compiler");
  compiler.SetAttribute("discardvisual", "true");
  compiler.SetAttribute("fusestatic", "true");
  compiler.SetAttribute("balanceinertia", "true");
  // Masses and inertias come from the URDF's <inertial> only, never from the added spheres.
  compiler.SetAttribute("inertiafromgeom", "false");
  compiler.SetAttribute("angle", "radian");
  mujoco.InsertEndChild(compiler);
  TiXmlElement world("link");
  world.SetAttribute("name", kWorldLink);
  addGround(world, setup.terrain);
  TiXmlElement floating("joint"), parent("parent"), child("child");
  floating.SetAttribute("name", kFloatingJoint);
  floating.SetAttribute("type", "floating");
  parent.SetAttribute("link", kWorldLink);
  child.SetAttribute("link", model.body(0).name);
  floating.InsertEndChild(parent);
  floating.InsertEndChild(child);
  TiXmlNode* first = urdf->FirstChild();
  urdf->InsertBeforeChild(first, mujoco);
  urdf->InsertBeforeChild(first, world);
  urdf->InsertBeforeChild(first, floating);
  TiXmlPrinter printer;
  doc.Accept(&printer);
  return printer.CStr();
}

struct MujocoRobot::Impl {
  struct Push {
    int body = 0;
    Eigen::Vector3d force_W = Eigen::Vector3d::Zero();
    double from_s = 0, until_s = 0;
    PushOptions::Phase phase = PushOptions::Phase::Any;
    double armed_s = 0, duration_s = 0;
    std::string name;
  };

  SimbodyPlantOptions sim;
  MujocoOptions options;
  PlantSetup setup;
  std::string robot_name;
  double urdf_mass_kg = 0;
  int n = 0;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> qpos_adr, dof_adr;  // per controlled joint
  int base_body = 1;
  int foot_body[2] = {-1, -1};           // MuJoCo body ids
  Eigen::Isometry3d X_foot_sole[2];
  std::vector<int> non_foot_bodies;      // MuJoCo body ids (the model's non-foot bodies)
  std::vector<std::string> non_foot_names;
  int n_spheres = 0;
  Eigen::VectorXd kp, kd, effort, coulomb, viscous, bandwidth_hz;
  Eigen::VectorXd implicit_damping;  // per joint, as written to dof_damping [N m s/rad]
  // Position mode: the servo references; torque mode: the command in force and the delivered torque.
  Eigen::VectorXd q_ref;
  bool torque_mode = false;
  io::JointTorqueCommand command;
  Eigen::VectorXd tau_delivered, tau_applied;
  std::vector<Push> pushes;
  Eigen::Vector3d manual_push_W = Eigen::Vector3d::Zero();
  double manual_from_s = 0, manual_until_s = -1;
  SensorPipeline sensors;
  FallState fall;
  FootSlipTracker slip;
  double true_normal_force_n[2] = {0, 0};
  double start_base_height = 0, cycle_start_s = 0, wall_s = 0;
  long steps = 0;

  Impl(const SimbodyPlantOptions& s, const MujocoOptions& o, const PlantSetup& p, int n_joints)
      : sim(s), options(o), setup(p), n(n_joints), sensors(p.profile, n_joints, s.gravity_mps2) {}
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  Eigen::Isometry3d bodyPose(int b) const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) X.linear()(r, c) = d->xmat[9 * b + 3 * r + c];
      X.translation()[r] = d->xpos[3 * b + r];
    }
    return X;
  }
  void applyForces();
  void setImplicitDamping();
  void step();
  void stepTo(double t_s);
  void sampleTruth();
  void footWrenches(io::Wrench wrench_S[2]);
  void trackSlip();
  void triggerPhasePushes();
  void checkFall();
  void setSoftGround();
};

// Simbody's soft ground is a spring k_s [N/m] and damper c_s [N s/m] per contact point. MuJoCo's contact
// is a soft constraint: with the direct solref (-k', -b') it tracks the reference acceleration
// a_ref = -b v - k d r (k = k' / d_max^2, b = b' / d_max), regularised by R = (1 - d) / d A, A MuJoCo's
// approximation of the contact's inverse effective mass (efc_diagApprox: the bodies' translational
// inverse weights at qpos0, body_invweight0). At rest the constraint force f then satisfies
// (1 - d) / d A f = k d |r|: Simbody's spring f = k_s |r| needs k = (1 - d) A k_s / d^2, i.e.
// k' = (1 - d) A k_s, and the damper likewise b' = d_max A c_s. Measured on the standing iCub (2e4 N/m):
// MuJoCo sinks 2.6 mm more than on its default contact, Simbody 2.1 mm more than on its rigid ground
// (the exact n^T J M^-1 J^T n at the posture, 5-10 x larger than MuJoCo's approximation, sank 0.0 mm:
// MuJoCo regularises with the approximation). Only the spheres' solref counts (the floor's solmix 0).
void MujocoRobot::Impl::setSoftGround() {
  // Either terrain key makes the ground Simbody's law; the other one is then [sim]'s, as on Simbody.
  const TerrainOptions& t = setup.terrain;
  if (!(t.stiffness_npm > 0) && !(t.damping_nspm >= 0)) return;
  const double k_s = t.stiffness_npm > 0 ? t.stiffness_npm : sim.contact_stiffness_npm;
  const double c_s = t.damping_nspm >= 0 ? t.damping_nspm : sim.contact_damping_nspm;
  const double dmax = options.solimp_dmax;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == 0) continue;
    const double a = m->body_invweight0[2 * m->geom_bodyid[g]];  // translational [1/kg]
    m->geom_solref[mjNREF * g] = -(1 - dmax) * a * k_s;
    m->geom_solref[mjNREF * g + 1] = -dmax * a * c_s;
  }
}

// The share of each joint's torque that is linear in its velocity goes to MuJoCo's joint damping, which
// its Euler and implicit integrators integrate implicitly: a servo's kd on a light joint (an ankle
// without reflected inertia, kd / I ~ 1e4 1/s) is unstable at a 1 ms explicit step, stable so. The
// torque written to qfrc_applied adds that share back (+ d u), so the total is the law's exactly.
// Position mode: the servo's kd and the viscous friction; torque mode: the viscous friction, plus the
// command's damping when the joint's torque loop is instant (a lagged torque is not linear in u).
void MujocoRobot::Impl::setImplicitDamping() {
  for (int j = 0; j < n; ++j) {
    double dj = viscous[j];
    if (!torque_mode) dj += kd[j];
    else if (bandwidth_hz[j] == 0) dj += command.damping[j];
    implicit_damping[j] = dj;
    m->dof_damping[dof_adr[static_cast<std::size_t>(j)]] = dj;
  }
}

// Every physics step: the joint torques of the mode in force from the current state, friction, pushes.
void MujocoRobot::Impl::applyForces() {
  const double t = d->time;
  for (int j = 0; j < n; ++j) {
    const double q = d->qpos[qpos_adr[static_cast<std::size_t>(j)]];
    const double u = d->qvel[dof_adr[static_cast<std::size_t>(j)]];
    double tau;
    if (torque_mode) {
      const double wanted = command.feedforward_torque[j] + command.stiffness[j] * (command.position[j] - q) +
                            command.damping[j] * (command.velocity[j] - u);
      // The torque loop's first-order lag, exact for the command held over this step (of any length).
      const double alpha = bandwidth_hz[j] > 0 ? 1 - std::exp(-2 * kPi * bandwidth_hz[j] * m->opt.timestep) : 1.0;
      tau_delivered[j] += alpha * (std::clamp(wanted, -effort[j], effort[j]) - tau_delivered[j]);
      tau = tau_delivered[j];
    } else {
      tau = std::clamp(kp[j] * (q_ref[j] - q) - kd[j] * u, -effort[j], effort[j]);
    }
    tau_applied[j] = tau;
    const double friction = coulomb[j] * std::clamp(u / kFrictionBand_radps, -1.0, 1.0) + viscous[j] * u;
    // MuJoCo applies -implicit_damping u itself (see setImplicitDamping).
    d->qfrc_applied[dof_adr[static_cast<std::size_t>(j)]] = tau - friction + implicit_damping[j] * u;
  }
  // Pushes on the bodies' centres of mass (xfrc_applied acts there).
  for (int k = 0; k < 6 * m->nbody; ++k) d->xfrc_applied[k] = 0;
  if (manual_from_s <= t && t < manual_until_s)
    for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * base_body + k] += manual_push_W[k];
  for (const Push& p : pushes)
    if (p.from_s <= t && t < p.until_s)
      for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * p.body + k] += p.force_W[k];
}

void MujocoRobot::Impl::step() {
  applyForces();
  mj_step(m, d);
  ++steps;
}

void MujocoRobot::Impl::stepTo(double t_s) {
  const double h = options.timestep_s;
  if (!sim.exact_reference_times) {
    // Whole physics steps: the last one ends within half a step of t_s (a reference written within a
    // period acts from the nearest step boundary).
    while (d->time < t_s - 0.5 * h) step();
    return;
  }
  // Time-true runs: land on t_s itself (a shorter last step), so that a reference written then acts from
  // that instant, as the Simbody plant's exact_reference_times does.
  for (double left = t_s - d->time; left > 1e-9 * h; left = t_s - d->time) {
    m->opt.timestep = left >= h * (1 - 1e-9) ? h : left;
    step();
  }
  m->opt.timestep = h;
}

// Force and torque of the ground on each foot, in its sole frame, about the sole origin, from MuJoCo's
// contacts of the current mjData (after mj_forward or mj_step).
void MujocoRobot::Impl::footWrenches(io::Wrench wrench_S[2]) {
  Eigen::Vector3d force[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3d torque[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Isometry3d X_WS[2];
  for (int f = 0; f < 2; ++f) X_WS[f] = bodyPose(foot_body[f]) * X_foot_sole[f];
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
    int f = -1;
    double sign = 0;
    // mj_contactForce: the force in the contact frame, acting on geom2 (the normal points from geom1 to geom2).
    for (int k = 0; k < 2; ++k) {
      if (b2 == foot_body[k]) f = k, sign = 1;
      else if (b1 == foot_body[k]) f = k, sign = -1;
    }
    if (f < 0) continue;
    mjtNum local[6];
    mj_contactForce(m, d, i, local);
    Eigen::Vector3d F_W = Eigen::Vector3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int a = 0; a < 3; ++a) F_W[a] += c.frame[3 * r + a] * local[r];  // rows of frame: normal, tangents
    F_W *= sign;
    const Eigen::Vector3d p(c.pos[0], c.pos[1], c.pos[2]);
    force[f] += F_W;
    torque[f] += (p - X_WS[f].translation()).cross(F_W);
  }
  for (int f = 0; f < 2; ++f) {
    true_normal_force_n[f] = force[f].z();
    wrench_S[f].head<3>() = X_WS[f].linear().transpose() * force[f];
    wrench_S[f].tail<3>() = X_WS[f].linear().transpose() * torque[f];
  }
}

// The truth the sensors see, at the current state: mj_forward gives the accelerations and contact
// forces of this very state (mj_step's belong to the state it started from).
void MujocoRobot::Impl::sampleTruth() {
  applyForces();
  mj_forward(m, d);
  SensorTruth& t = sensors.truth();
  t.time_s = d->time;
  for (int j = 0; j < n; ++j) {
    t.joint_positions[j] = d->qpos[qpos_adr[static_cast<std::size_t>(j)]];
    t.joint_velocities[j] = d->qvel[dof_adr[static_cast<std::size_t>(j)]];
  }
  footWrenches(t.sole_wrench_S);
  t.X_WB = bodyPose(base_body);
  // The free joint's velocity: linear of the body origin in W, then angular in the body frame.
  const Eigen::Vector3d w_B(d->qvel[3], d->qvel[4], d->qvel[5]);
  t.angular_velocity_W = t.X_WB.linear() * w_B;
  t.origin_acceleration_W = Eigen::Vector3d(d->qacc[0], d->qacc[1], d->qacc[2]);
}

void MujocoRobot::Impl::trackSlip() {
  const double weight = mj_getTotalmass(m) * sim.gravity_mps2;
  Eigen::Vector2d xy[2];
  for (int f = 0; f < 2; ++f) xy[f] = (bodyPose(foot_body[f]) * X_foot_sole[f]).translation().head<2>();
  slip.update(xy, true_normal_force_n, weight);
}

void MujocoRobot::Impl::triggerPhasePushes() {
  const double t = d->time;
  const double weight = mj_getTotalmass(m) * sim.gravity_mps2;
  for (Push& p : pushes) {
    if (p.phase == PushOptions::Phase::Any || std::isfinite(p.from_s) || t < p.armed_s - 1e-9) continue;
    if (supportPhaseHolds(p.phase, true_normal_force_n[0], true_normal_force_n[1], weight)) {
      p.from_s = t;
      p.until_s = t + p.duration_s;
    }
  }
}

// The Simbody plant's fall criteria: the base below a share of its start height, or a non-foot body's
// origin or centre of mass within the clearance of the ground.
void MujocoRobot::Impl::checkFall() {
  if (fall.fallen) return;
  // MuJoCo resets an unstable simulation to its initial state: that is the end of the run.
  for (const int w : {mjWARN_BADQACC, mjWARN_BADQVEL, mjWARN_BADQPOS})
    if (d->warning[w].number > 0) {
      fall = {true, d->time, fmt::format("MuJoCo: unstable simulation (non-finite or huge state at dof {}); a smaller "
                                         "[sim.mujoco] timestep_s or softer gains", d->warning[w].lastinfo)};
      return;
    }
  const TerrainOptions& ground = setup.terrain;
  const auto heightAbove = [&](const mjtNum* p) { return p[2] - ground.height(p[0], p[1]); };
  const double z = heightAbove(d->xpos + 3 * base_body);
  if (z < sim.fall_height_ratio * start_base_height) {
    fall = {true, d->time, fmt::format("base height {:.3f} m < {:.0f}% of {:.3f} m", z, 100 * sim.fall_height_ratio,
                                       start_base_height)};
    return;
  }
  for (std::size_t k = 0; k < non_foot_bodies.size(); ++k) {
    const int b = non_foot_bodies[k];
    if (std::min(heightAbove(d->xpos + 3 * b), heightAbove(d->xipos + 3 * b)) < sim.body_ground_clearance_m) {
      fall = {true, d->time, fmt::format("body '{}' touches the ground", non_foot_names[k])};
      return;
    }
  }
}

MujocoRobot::MujocoRobot(const model::RobotDescription& robot, const SimbodyPlantOptions& sim,
                         const MujocoOptions& options, const PlantSetup& setup)
    : impl_(std::make_unique<Impl>(sim, options, setup, robot.model.nJoints())) {
  Impl& I = *impl_;
  const model::RobotModel& model = robot.model;
  I.robot_name = robot.name;
  I.urdf_mass_kg = model.totalMass();
  // The period boundaries are whole physics steps (a [sim.mujoco] table checks it at load; without one
  // the default step must still divide the control period).
  const double steps_per_period = sim.period_s / options.timestep_s;
  if (std::abs(steps_per_period - std::round(steps_per_period)) > 1e-6)
    throw io::ConfigError("", 0, 0, "sim.mujoco.timestep_s",
                          fmt::format("the control period ({} s) must be a whole multiple of MuJoCo's step ({} s), got {} "
                                      "steps per period: set [sim.mujoco] timestep_s", sim.period_s, options.timestep_s,
                                      steps_per_period));
  if (setup.terrain.slope_deg != 0 && setup.terrain.step_height_m != 0)
    throw io::ConfigError("", 0, 0, "plant.terrain",
                          "the MuJoCo engine takes a slope or a step, not both at once (the Simbody plant adds them)");
  // Soft ground (the terrain's stiffness / damping per contact point): setSoftGround, after compiling.
  mju_user_warning = quietWarning;  // process-wide; MuJoCo's own default only writes the log file
  // Compile: the edited URDF from memory (a virtual file beside nothing: it references no files).
  const std::string text = modelText(robot, options, setup);
  {
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* file_name = "telewalk_robot.urdf";
    if (mj_makeEmptyFileVFS(vfs.get(), file_name, static_cast<int>(text.size())) != 0)
      throw std::runtime_error("MuJoCo: could not create the virtual model file");
    std::copy(text.begin(), text.end(), static_cast<char*>(vfs->filedata[vfs->nfile - 1]));
    char error[1000] = "";
    I.m = mj_loadXML(file_name, vfs.get(), error, sizeof(error));
    mj_deleteVFS(vfs.get());
    if (!I.m) {
      std::string why = error;  // MuJoCo's message spans lines ("Error: ...\nObject name = ..."): one line here
      std::replace(why.begin(), why.end(), '\n', ' ');
      failAtUrdfKey(robot, fmt::format("MuJoCo {} cannot compile {}: {}", mj_versionString(), robot.urdf_path.string(), why));
    }
  }
  mjModel* m = I.m;
  // Joints: the controlled ones by name; every other movable joint was made fixed.
  const int n = model.nJoints();
  I.qpos_adr.resize(static_cast<std::size_t>(n));
  I.dof_adr.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, model.joint(j).name.c_str());
    if (id < 0) failAtUrdfKey(robot, fmt::format("MuJoCo's model lacks joint '{}'", model.joint(j).name));
    I.qpos_adr[static_cast<std::size_t>(j)] = m->jnt_qposadr[id];
    I.dof_adr[static_cast<std::size_t>(j)] = m->jnt_dofadr[id];
    // The Simbody plant has no joint limits (the controller keeps within them): neither has this one.
    m->jnt_limited[id] = 0;
  }
  if (m->nv != 6 + n)
    failAtUrdfKey(robot, fmt::format("MuJoCo's model has {} degrees of freedom, the robot description {}", m->nv, 6 + n));
  // Bodies by the names of the model's (merged) bodies.
  std::vector<int> body_id(static_cast<std::size_t>(model.nBodies()));
  for (int b = 0; b < model.nBodies(); ++b) {
    body_id[static_cast<std::size_t>(b)] = mj_name2id(m, mjOBJ_BODY, model.body(b).name.c_str());
    if (body_id[static_cast<std::size_t>(b)] < 0)
      failAtUrdfKey(robot, fmt::format("MuJoCo's model lacks body '{}' (fused otherwise than the robot description)",
                                       model.body(b).name));
  }
  I.base_body = body_id[0];
  const int sole_frames[2] = {robot.frames.left_sole, robot.frames.right_sole};
  for (int f = 0; f < 2; ++f) {
    const model::Frame& sole = model.frame(sole_frames[f]);
    I.foot_body[f] = body_id[static_cast<std::size_t>(sole.body)];
    I.X_foot_sole[f] = sole.X_body_frame;
  }
  for (int b = 0; b < model.nBodies(); ++b)
    if (b != model.frame(sole_frames[0]).body && b != model.frame(sole_frames[1]).body) {
      I.non_foot_bodies.push_back(body_id[static_cast<std::size_t>(b)]);
      I.non_foot_names.push_back(model.body(b).name);
    }
  // Model mismatch: the Simbody plant's draws (one per model body, in body order, from the seed), on
  // the same bodies. MuJoCo keeps the rotational inertia principal, so the common scale applies as is.
  const ModelMismatchOptions& mm = setup.profile.mismatch;
  Rng mismatch_rng(setup.profile.seed);
  for (int b = 0; b < model.nBodies(); ++b) {
    const double f_mass = 1 + mismatch_rng.symmetric(mm.mass_ratio);
    const Eigen::Vector3d f_com(1 + mismatch_rng.symmetric(mm.com_ratio), 1 + mismatch_rng.symmetric(mm.com_ratio),
                                1 + mismatch_rng.symmetric(mm.com_ratio));
    const double f_inertia = 1 + mismatch_rng.symmetric(mm.inertia_ratio);
    const int id = body_id[static_cast<std::size_t>(b)];
    m->body_mass[id] *= f_mass;
    // MuJoCo's CoM is in the body frame like the model's: the same per-coordinate factors.
    const Eigen::Vector3d c = model.body(b).com_B.cwiseProduct(f_com);
    for (int k = 0; k < 3; ++k) m->body_ipos[3 * id + k] = c[k];
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * id + k] *= f_inertia;
  }
  // Engine parameters, gravity, friction and soft contact on every geom (the soles' spheres, the floor).
  m->opt.timestep = options.timestep_s;
  m->opt.integrator = options.integrator == "rk4" ? mjINT_RK4 : options.integrator == "implicit" ? mjINT_IMPLICIT : mjINT_EULER;
  m->opt.cone = options.cone == "elliptic" ? mjCONE_ELLIPTIC : mjCONE_PYRAMIDAL;
  m->opt.iterations = options.solver_iterations;
  m->opt.gravity[0] = m->opt.gravity[1] = 0;
  m->opt.gravity[2] = -sim.gravity_mps2;
  const double mu = setup.terrain.friction_coefficient >= 0 ? setup.terrain.friction_coefficient : sim.friction_coefficient;
  for (int g = 0; g < m->ngeom; ++g) {
    const bool floor = m->geom_bodyid[g] == 0;
    if (!floor) ++I.n_spheres;
    // Spheres touch the floor only: contype 1 meets conaffinity 1 of the floor, never another sphere.
    m->geom_contype[g] = floor ? 0 : 1;
    m->geom_conaffinity[g] = floor ? 1 : 0;
    m->geom_condim[g] = 3;
    m->geom_friction[3 * g] = mu;
    m->geom_friction[3 * g + 1] = m->geom_friction[3 * g + 2] = 0;
    m->geom_solref[mjNREF * g] = options.solref_timeconst_s;
    m->geom_solref[mjNREF * g + 1] = options.solref_dampratio;
    m->geom_solimp[mjNIMP * g] = options.solimp_dmin;
    m->geom_solimp[mjNIMP * g + 1] = options.solimp_dmax;
    m->geom_solimp[mjNIMP * g + 2] = options.solimp_width_m;
    m->geom_margin[g] = m->geom_gap[g] = 0;
    m->geom_group[g] = floor ? kGroundGroup : 0;  // for the ground's ray casts (groundHeightByRay)
    // A contact's solref and solimp mix the two geoms' by solmix: the sole spheres' alone (soft ground).
    m->geom_solmix[g] = floor ? 0.0 : 1.0;
  }
  // Servo gains, effort limits, friction, reflected inertia and torque bandwidth: the Simbody plant's
  // resolution of the robot TOML's groups (a joint in no group gets the default scaled by m g h_com).
  const double kp_default = sim.servo_default_stiffness * robot.derived.mass_kg * sim.gravity_mps2 * robot.derived.com_height_m;
  I.kp.resize(n);
  I.kd.resize(n);
  I.effort.resize(n);
  I.coulomb = Eigen::VectorXd::Zero(n);
  I.viscous = Eigen::VectorXd::Zero(n);
  I.bandwidth_hz = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    I.kp[j] = kp_default;
    I.kd[j] = sim.servo_default_damping_s * kp_default;
    const int g = robot.joint_group.empty() ? -1 : robot.joint_group[static_cast<std::size_t>(j)];
    const model::JointGroup* group = g >= 0 ? &robot.groups[static_cast<std::size_t>(g)] : nullptr;
    if (group && group->servo_kp > 0) {
      I.kp[j] = group->servo_kp;
      I.kd[j] = group->servo_kd;
    }
    if (group && setup.profile.joint_friction) {
      I.coulomb[j] = group->friction_coulomb_nm;
      I.viscous[j] = group->friction_viscous_nms;
    }
    const int dof = I.dof_adr[static_cast<std::size_t>(j)];
    m->dof_armature[dof] = group && setup.profile.reflected_inertia ? group->reflected_inertia_kgm2 : 0.0;
    m->dof_damping[dof] = 0;
    m->dof_frictionloss[dof] = 0;
    I.effort[j] = robot.effort_limits.size() == n ? robot.effort_limits[j] : model.joint(j).effort_limit;
    if (group) I.bandwidth_hz[j] = group->torque_bandwidth_hz;
  }
  I.q_ref = Eigen::VectorXd::Zero(n);
  I.command.resize(n);
  I.tau_delivered = Eigen::VectorXd::Zero(n);
  I.tau_applied = Eigen::VectorXd::Zero(n);
  I.implicit_damping = Eigen::VectorXd::Zero(n);
  // Scheduled pushes on the named link's body (the base when unnamed), at its centre of mass.
  for (const PushOptions& p : setup.pushes) {
    const int b = pushBody(p, robot);
    const double a = p.direction_deg * kPi / 180, f = p.impulse_ns / p.duration_s;
    const bool by_phase = p.at_phase != PushOptions::Phase::Any;
    const double never = std::numeric_limits<double>::infinity();
    I.pushes.push_back({body_id[static_cast<std::size_t>(b)], Eigen::Vector3d(f * std::cos(a), f * std::sin(a), 0),
                        by_phase ? never : p.time_s, by_phase ? never : p.time_s + p.duration_s, p.at_phase, p.time_s,
                        p.duration_s, p.name});
  }
  I.d = mj_makeData(m);
  // Derived constants (subtree masses, the reference inertias) after the edits above; the static geoms
  // placed (mj_forward) before any reset.
  mj_setConst(m, I.d);
  I.setSoftGround();  // after mj_setConst: body_invweight0 of the mismatched bodies
  mj_forward(m, I.d);
}

MujocoRobot::~MujocoRobot() = default;

void MujocoRobot::reset(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s) {
  Impl& I = *impl_;
  mj_resetData(I.m, I.d);
  const Eigen::Quaterniond q_WB(X_WB.linear());
  for (int k = 0; k < 3; ++k) I.d->qpos[k] = X_WB.translation()[k];
  I.d->qpos[3] = q_WB.w();
  I.d->qpos[4] = q_WB.x();
  I.d->qpos[5] = q_WB.y();
  I.d->qpos[6] = q_WB.z();
  for (int j = 0; j < I.n; ++j) I.d->qpos[I.qpos_adr[static_cast<std::size_t>(j)]] = s[j];
  I.q_ref = s;
  I.torque_mode = false;
  I.setImplicitDamping();
  I.tau_delivered.setZero();
  I.manual_until_s = -1;
  for (Impl::Push& p : I.pushes)
    if (p.phase != PushOptions::Phase::Any) p.from_s = p.until_s = std::numeric_limits<double>::infinity();
  I.start_base_height = X_WB.translation().z() - I.setup.terrain.height(X_WB.translation().x(), X_WB.translation().y());
  I.fall = FallState{};
  I.wall_s = 0;
  I.steps = 0;
  I.cycle_start_s = I.d->time;
  I.sampleTruth();
  I.sensors.restart();
  I.slip.reset();
  I.trackSlip();
}

int MujocoRobot::nJoints() const { return impl_->n; }
double MujocoRobot::periodSeconds() const { return impl_->sim.period_s; }
double MujocoRobot::time() const { return impl_->d->time; }
double MujocoRobot::cycleStartTime() const { return impl_->cycle_start_s; }
bool MujocoRobot::hasFallen() const { return impl_->fall.fallen; }
const FallState& MujocoRobot::fallState() const { return impl_->fall; }
double MujocoRobot::integrationWallSeconds() const { return impl_->wall_s; }
const FootSlip& MujocoRobot::footSlip() const { return impl_->slip.slip(); }
long MujocoRobot::steps() const { return impl_->steps; }
const Eigen::VectorXd& MujocoRobot::appliedJointTorques() const { return impl_->tau_applied; }
const Eigen::VectorXd& MujocoRobot::servoKp() const { return impl_->kp; }
const Eigen::VectorXd& MujocoRobot::servoKd() const { return impl_->kd; }
Eigen::Isometry3d MujocoRobot::trueBasePose() const { return impl_->bodyPose(impl_->base_body); }
double MujocoRobot::plantMass() const { return mj_getTotalmass(impl_->m); }
double MujocoRobot::groundHeightByRay(double x, double y) const {
  const mjtNum from[3] = {x, y, 100.0}, down[3] = {0, 0, -1};
  mjtByte groups[mjNGROUP] = {0};
  groups[kGroundGroup] = 1;
  int geom = -1;
  const mjtNum distance = mj_ray(impl_->m, impl_->d, from, down, groups, 1, -1, &geom);
  return geom < 0 ? -std::numeric_limits<double>::infinity() : from[2] - distance;
}

Eigen::Vector2d MujocoRobot::trueNormalForces() const {
  return {impl_->true_normal_force_n[0], impl_->true_normal_force_n[1]};
}

Eigen::Vector3d MujocoRobot::trueComPosition() const {
  // subtree_com of the world body: the whole robot's centre of mass (kinematics of the last step).
  const mjtNum* c = impl_->d->subtree_com;
  return {c[0], c[1], c[2]};
}

Eigen::Vector3d MujocoRobot::trueComVelocity() const {
  const Impl& I = *impl_;
  // The momentum over the mass: each body's mass times the velocity of its centre of mass (mjOBJ_BODY
  // is the body's inertial frame; rows 3-5 the linear velocity, in W with flg_local 0). Needs the
  // velocities of the current state (mj_forward at each period boundary).
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int b = 1; b < I.m->nbody; ++b) {
    mjtNum v[6];
    mj_objectVelocity(I.m, I.d, mjOBJ_BODY, b, v, 0);
    p += I.m->body_mass[b] * Eigen::Vector3d(v[3], v[4], v[5]);
  }
  return p / mj_getTotalmass(I.m);
}

std::string MujocoRobot::describe() const {
  const Impl& I = *impl_;
  return fmt::format("MuJoCo {} robot: {} bodies, {} joints, {} contact spheres, {} integrator, step {} s, {} cone, "
                     "profile {}", mj_versionString(), I.m->nbody - 1, I.n, I.n_spheres, I.options.integrator,
                     I.options.timestep_s, I.options.cone, I.setup.profile.name);
}

MujocoModelReport MujocoRobot::report() const {
  const Impl& I = *impl_;
  MujocoModelReport r;
  r.n_bodies = I.m->nbody;
  r.n_geoms = I.m->ngeom;
  r.n_joints = I.m->njnt;
  r.nq = I.m->nq;
  r.nv = I.m->nv;
  r.n_contact_spheres = I.n_spheres;
  r.n_motors = I.n;
  r.mass_kg = mj_getTotalmass(I.m);
  r.urdf_mass_kg = I.urdf_mass_kg;
  for (int b = 0; b < I.m->nbody; ++b) r.body_names.emplace_back(mj_id2name(I.m, mjOBJ_BODY, b));
  return r;
}

bool MujocoRobot::read(io::RobotMeasurement& m) {
  impl_->sensors.read(m);
  return true;
}

bool MujocoRobot::writePositionReferences(const Eigen::Ref<const Eigen::VectorXd>& q_ref) {
  if (q_ref.size() != nJoints() || !q_ref.allFinite()) return false;
  impl_->q_ref = q_ref;
  if (impl_->torque_mode) {
    impl_->torque_mode = false;
    impl_->setImplicitDamping();
  }
  return true;
}

bool MujocoRobot::writeTorqueCommand(const io::JointTorqueCommand& command) {
  Impl& I = *impl_;
  if (!command.isValid(I.n)) return false;
  I.command = command;  // into the preallocated vectors: equal sizes (isValid), no allocation
  // From position mode, the lagged torque starts at what the servos delivered last.
  if (!I.torque_mode) I.tau_delivered = I.tau_applied;
  I.torque_mode = true;
  I.setImplicitDamping();
  return true;
}

std::vector<AppliedPush> MujocoRobot::appliedPushes() const {
  std::vector<AppliedPush> out;
  for (const Impl::Push& p : impl_->pushes)
    if (std::isfinite(p.from_s) && p.from_s <= time() + 1e-9) out.push_back({p.name, p.from_s});
  return out;
}

void MujocoRobot::push(const Eigen::Vector3d& force_W, double duration_s) {
  impl_->manual_push_W = force_W;
  impl_->manual_from_s = time();
  impl_->manual_until_s = time() + duration_s;
}

void MujocoRobot::integrateWithinPeriod(double t_s) {
  Impl& I = *impl_;
  const double t = std::min(t_s, I.cycle_start_s + I.sim.period_s);
  if (!(t > I.d->time)) return;
  const auto t0 = std::chrono::steady_clock::now();
  I.stepTo(t);
  I.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void MujocoRobot::waitForNextCycle() {
  Impl& I = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  // The period's end from its start: whole steps, so the boundary is the step count, not float sums.
  I.stepTo(I.cycle_start_s + I.sim.period_s);
  I.cycle_start_s = I.d->time;
  I.sampleTruth();
  I.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  I.sensors.sample();
  I.trackSlip();
  I.triggerPhasePushes();
  I.checkFall();
}

}  // namespace telewalk::sim
