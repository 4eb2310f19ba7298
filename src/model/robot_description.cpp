#include "model/robot_description.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <tuple>

#include "io/config.hpp"
#include "io/sha256.hpp"
#include "model/kinematics.hpp"
#include "model/stance.hpp"

namespace telewalk::model {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

// [frames] keys whose frame may be a URDF link name or an offset from a link; `base` is the floating
// base's own link and is always a link name.
constexpr const char* kOffsetFrameKeys[] = {"left_sole", "right_sole", "left_hand", "right_hand", "head", "torso"};

bool isOffsetFrame(const io::ConfigTable& frames, std::string_view key) { return frames.hasTable(key); }

// `key = { link = "...", xyz = [x, y, z], rpy = [roll, pitch, yaw] }`: metres and radians in the link's
// frame, rotation R = Rz(yaw) Ry(pitch) Rx(roll) as in URDF origins. The frame is added under the key's
// own name (`left_sole`, ...) unless `name` gives another.
FrameOffset readFrameOffset(const io::ConfigTable& frames, const std::string& key) {
  const io::ConfigTable t = frames.table(key);
  t.rejectUnknownKeys({"link", "xyz", "rpy", "name"});
  FrameOffset f;
  f.name = t.has("name") ? t.getString("name") : key;
  if (f.name.empty()) t.fail("name", "expected a non-empty frame name");
  f.link = t.getString("link");
  const auto xyz = t.has("xyz") ? t.getDoubleArray("xyz", 3, io::Range::between(-2.0, 2.0)) : std::vector<double>{0, 0, 0};
  const double two_pi = 2 * std::numbers::pi;
  const auto rpy = t.has("rpy") ? t.getDoubleArray("rpy", 3, io::Range::between(-two_pi, two_pi)) : std::vector<double>{0, 0, 0};
  f.X_link_frame.translation() << xyz[0], xyz[1], xyz[2];
  f.X_link_frame.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX())).toRotationMatrix();
  return f;
}

int requireFrame(const io::ConfigTable& t, const RobotModel& model, std::string_view key) {
  if (isOffsetFrame(t, key)) {
    const io::ConfigTable o = t.table(key);
    const int f = model.findFrame(o.has("name") ? o.getString("name") : std::string(key));
    if (f < 0) t.fail(key, "internal: the offset frame was not added to the model");
    return f;
  }
  const std::string name = t.getString(key);
  const int f = model.findFrame(name);
  if (f < 0) t.fail(key, fmt::format("the URDF has no link (frame) named '{}' (a frame the URDF lacks can be declared as "
                                     "an offset from a link: {} = {{ link = \"...\", xyz = [x, y, z], rpy = [r, p, y] }})",
                                     name, key));
  return f;
}

int optionalFrame(const io::ConfigTable& t, const RobotModel& model, std::string_view key) {
  return t.has(key) ? requireFrame(t, model, key) : -1;
}

// [a, b] with a < b, e.g. [back, front].
std::pair<double, double> readInterval(const io::ConfigTable& t, std::string_view key, const char* lo, const char* hi) {
  const auto v = t.getDoubleArray(key, 2, io::Range::between(-2.0, 2.0));
  if (!(v[0] < v[1]))
    t.fail(key, fmt::format("expected [{}, {}] with {} < {} (metres in the sole frame), got [{}, {}]", lo, hi, lo, hi,
                            v[0], v[1]));
  return {v[0], v[1]};
}

SoleRectangle readRectangle(const io::ConfigTable& t, const std::string& prefix) {
  SoleRectangle r;
  std::tie(r.x_min, r.x_max) = readInterval(t, prefix + "_x", "back", "front");
  std::tie(r.y_min, r.y_max) = readInterval(t, prefix + "_y", "right", "left");
  return r;
}

bool inside(const SoleRectangle& inner, const SoleRectangle& outer) {
  return inner.x_min >= outer.x_min && inner.x_max <= outer.x_max && inner.y_min >= outer.y_min &&
         inner.y_max <= outer.y_max;
}

// The footprint of the collision boxes of the body that carries `sole_frame`, in the sole frame: the
// bounding rectangle of their corners, at the height of the lowest corner. Empty when there are none.
std::optional<SoleRectangle> boxFootprint(const RobotModel& model, int sole_frame, std::string& links) {
  const Frame& sole = model.frame(sole_frame);
  const Eigen::Isometry3d X_sole_body = sole.X_body_frame.inverse();
  SoleRectangle r{kInf, -kInf, kInf, -kInf, kInf};
  bool any = false;
  for (const CollisionShape& s : model.collisionShapes()) {
    if (s.body != sole.body || s.type != CollisionShape::Type::Box) continue;
    any = true;
    if (links.find("'" + s.link + "'") == std::string::npos) links += fmt::format("{}'{}'", links.empty() ? "" : ", ", s.link);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner(((k & 1) ? 0.5 : -0.5) * s.size.x(), ((k & 2) ? 0.5 : -0.5) * s.size.y(),
                                   ((k & 4) ? 0.5 : -0.5) * s.size.z());
      const Eigen::Vector3d p = X_sole_body * s.X_body_shape * corner;
      r.x_min = std::min(r.x_min, p.x());
      r.x_max = std::max(r.x_max, p.x());
      r.y_min = std::min(r.y_min, p.y());
      r.y_max = std::max(r.y_max, p.y());
      r.z = std::min(r.z, p.z());
    }
  }
  if (!any) return std::nullopt;
  return r;
}

RobotContact loadContact(const io::ConfigTable& root, const RobotModel& model, const RobotFrames& frames) {
  RobotContact c;
  const char* side[2] = {"left", "right"};
  auto declared = root.optionalTable("contact");
  if (declared) {
    declared->rejectUnknownKeys({"left_sole_x", "left_sole_y", "right_sole_x", "right_sole_y", "left_zmp_x",
                                 "left_zmp_y", "right_zmp_x", "right_zmp_y", "zmp_offset", "friction"});
    // A coefficient above 1.5 is no sole on any floor; below 0.05 no walking controller stands.
    c.friction = declared->getDouble("friction", c.friction, io::Range::between(0.05, 1.5));
    // [contact] with only `friction`: the soles still come from the collision boxes.
    if (declared->keys().size() == (declared->has("friction") ? 1u : 0u)) declared.reset();
  }
  if (auto& t = declared) {
    c.source = RobotContact::Source::Declared;
    c.detail = "[contact] of the robot TOML";
    for (int f = 0; f < 2; ++f) c.sole[f] = readRectangle(*t, fmt::format("{}_sole", side[f]));
    const char* zmp_keys[4] = {"left_zmp_x", "left_zmp_y", "right_zmp_x", "right_zmp_y"};
    int n_zmp = 0;
    for (const char* k : zmp_keys) n_zmp += t->has(k) ? 1 : 0;
    if (n_zmp != 0 && n_zmp != 4) {
      for (const char* k : zmp_keys)
        if (!t->has(k)) t->fail(k, "missing: give all four ZMP box keys (left_zmp_x/_y, right_zmp_x/_y) or none");
    }
    if (n_zmp == 4) {
      c.zmp_box_declared = true;
      for (int f = 0; f < 2; ++f) {
        const std::string prefix = fmt::format("{}_zmp", side[f]);
        c.zmp_box[f] = readRectangle(*t, prefix);
        if (!inside(c.zmp_box[f], c.sole[f]))
          t->fail(prefix + "_x", fmt::format("the ZMP box must lie inside the sole rectangle {}_sole_x/_y", side[f]));
      }
    }
    if (t->has("zmp_offset")) {
      const auto z = t->getDoubleArray("zmp_offset", 2, io::Range::between(-0.5, 0.5));
      c.zmp_offset = {z[0], z[1]};
    } else if (c.zmp_box_declared) {
      c.zmp_offset = {0.5 * (c.zmp_box[0].x_min + c.zmp_box[0].x_max), 0.0};
    } else {
      c.zmp_offset = {0.5 * (c.sole[0].x_min + c.sole[0].x_max), 0.0};
    }
    return c;
  }
  // No [contact]: the collision boxes on the sole links (or on the bodies those links merge into).
  c.source = RobotContact::Source::CollisionBoxes;
  const int sole_frame[2] = {frames.left_sole, frames.right_sole};
  std::string links;
  for (int f = 0; f < 2; ++f) {
    std::string foot_links;
    const auto r = boxFootprint(model, sole_frame[f], foot_links);
    if (!r) {
      const io::ConfigTable ft = root.table("frames");
      const std::string key = fmt::format("{}_sole", side[f]);
      throw io::ConfigError(
          ft.fileName(), ft.lineOf(key), 1, "contact",
          fmt::format("missing: no contact source for the {} foot: the robot TOML has no [contact] table and the URDF "
                      "has no collision box on the body of '{}' ({} mesh collision(s) cannot be used). Fix: add "
                      "[contact] with left_sole_x = [back, front], left_sole_y = [right, left], right_sole_x, "
                      "right_sole_y (metres, each in its sole frame: x forward, y left)",
                      side[f], model.frame(sole_frame[f]).name, model.nMeshCollisions()));
    }
    c.sole[f] = *r;
    links += fmt::format("{}{}", links.empty() ? "" : ", ", foot_links);
  }
  c.detail = "collision boxes of " + links;
  c.zmp_offset = {0.5 * (c.sole[0].x_min + c.sole[0].x_max), 0.0};
  return c;
}

JointRole parseRole(const io::ConfigTable& t) {
  const std::string r = t.getChoice("role", {"leg", "arm", "torso", "neck", "other"});
  if (r == "leg") return JointRole::Leg;
  if (r == "arm") return JointRole::Arm;
  if (r == "torso") return JointRole::Torso;
  if (r == "neck") return JointRole::Neck;
  return JointRole::Other;
}

void loadGroups(const io::ConfigTable& root, RobotDescription& d) {
  const int n = d.model.nJoints();
  d.joint_role.assign(n, JointRole::Other);
  d.joint_group.assign(n, -1);
  const auto groups = root.optionalTable("joint_groups");
  if (!groups) return;
  for (const std::string& name : groups->keys()) {
    const io::ConfigTable g = groups->table(name);
    g.rejectUnknownKeys({"role", "joints", "servo_kp", "servo_kd", "posture_weight", "posture_gain", "friction_coulomb_nm",
                        "friction_viscous_nms", "reflected_inertia_kgm2", "effort_limit_nm", "velocity_limit_radps",
                        "torque_bandwidth_hz"});
    JointGroup jg;
    jg.name = name;
    jg.role = parseRole(g);
    const auto joints = g.getStringArray("joints");
    if (joints.empty()) g.fail("joints", "expected at least one joint");
    for (const std::string& j : joints) {
      const int k = d.model.findJoint(j);
      if (k < 0) {
        const bool locked = d.model.lockedJoints().count(j) > 0;
        g.fail("joints", fmt::format("'{}' is not a controlled joint of the robot{}", j,
                                     locked ? " (it is locked: list it in [joints] controlled to group it)" : ""));
      }
      // joint_group[k] is this group's index (not yet in d.groups) when the joint is listed twice here.
      const int this_group = static_cast<int>(d.groups.size());
      if (d.joint_group[k] == this_group) g.fail("joints", fmt::format("'{}' is listed twice", j));
      if (d.joint_group[k] >= 0)
        g.fail("joints", fmt::format("'{}' is already in group '{}'", j, d.groups[d.joint_group[k]].name));
      d.joint_group[k] = this_group;
      d.joint_role[k] = jg.role;
      jg.joints.push_back(k);
    }
    jg.servo_kp = g.getDouble("servo_kp", -1.0, io::Range{0.0, 1e6, true, false});
    jg.servo_kd = g.getDouble("servo_kd", -1.0, io::Range{0.0, 1e5});
    if ((jg.servo_kp < 0) != (jg.servo_kd < 0)) g.fail(jg.servo_kp < 0 ? "servo_kp" : "servo_kd", "missing: give servo_kp and servo_kd together");
    jg.posture_weight = g.getDouble("posture_weight", -1.0, io::Range{0.0, 1e4, true, false});
    jg.posture_gain = g.getDouble("posture_gain", -1.0, io::Range{0.0, 1e3});
    jg.friction_coulomb_nm = g.getDouble("friction_coulomb_nm", 0.0, io::Range{0.0, 100.0});
    jg.friction_viscous_nms = g.getDouble("friction_viscous_nms", 0.0, io::Range{0.0, 100.0});
    jg.reflected_inertia_kgm2 = g.getDouble("reflected_inertia_kgm2", 0.0, io::Range{0.0, 10.0});
    jg.effort_limit_nm = g.getDouble("effort_limit_nm", -1.0, io::Range{0.0, RobotDescription::kPlaceholderLimit, true, true});
    jg.velocity_limit_radps = g.getDouble("velocity_limit_radps", -1.0,
                                          io::Range{0.0, RobotDescription::kPlaceholderLimit, true, true});
    jg.torque_bandwidth_hz = g.getDouble("torque_bandwidth_hz", 0.0, io::Range{0.0, 1e4});
    d.groups.push_back(std::move(jg));
  }
}

void capLimits(const io::ConfigTable& root, RobotDescription& d) {
  const int n = d.model.nJoints();
  d.effort_limits.resize(n);
  d.velocity_limits.resize(n);
  double real_effort = 0, real_velocity = 0;
  for (int j = 0; j < n; ++j) {
    const Joint& jt = d.model.joint(j);
    if (jt.effort_limit < RobotDescription::kPlaceholderLimit) real_effort = std::max(real_effort, jt.effort_limit);
    if (jt.velocity_limit < RobotDescription::kPlaceholderLimit) real_velocity = std::max(real_velocity, jt.velocity_limit);
  }
  std::optional<io::ConfigTable> t = root.optionalTable("limits");
  if (t) t->rejectUnknownKeys({"effort_cap_nm", "velocity_cap_radps"});
  const io::Range cap_range{0.0, RobotDescription::kPlaceholderLimit, true, true};
  if (t)
    for (const char* key : {"effort_cap_nm", "velocity_cap_radps"}) (void)t->getDouble(key, 1.0, cap_range);
  auto cap = [&](const char* key, double derived, const char* what) {
    if (t && t->has(key)) return t->getDouble(key, cap_range);
    if (derived > 0) return derived;
    if (t) t->fail(key, fmt::format("missing: every {} limit is a placeholder (>= 1e4); give the cap", what));
    root.fail("limits", fmt::format("missing: every {} limit is a placeholder (>= 1e4); add [limits] {}", what, key));
  };
  std::string effort_joints, velocity_joints;
  double effort_cap = -1, velocity_cap = -1;
  for (int j = 0; j < n; ++j) {
    const Joint& jt = d.model.joint(j);
    d.effort_limits[j] = jt.effort_limit;
    d.velocity_limits[j] = jt.velocity_limit;
    const int g = d.joint_group.empty() ? -1 : d.joint_group[j];
    if (g >= 0 && d.groups[g].effort_limit_nm > 0) {
      d.effort_limits[j] = d.groups[g].effort_limit_nm;  // the group's limit replaces the URDF's, placeholder or not
    } else if (jt.effort_limit >= RobotDescription::kPlaceholderLimit) {
      if (effort_cap < 0) effort_cap = cap("effort_cap_nm", real_effort, "effort");
      d.effort_limits[j] = effort_cap;
      effort_joints += fmt::format("{}{}", effort_joints.empty() ? "" : ", ", jt.name);
    }
    if (g >= 0 && d.groups[g].velocity_limit_radps > 0) {
      d.velocity_limits[j] = d.groups[g].velocity_limit_radps;
    } else if (jt.velocity_limit >= RobotDescription::kPlaceholderLimit) {
      if (velocity_cap < 0) velocity_cap = cap("velocity_cap_radps", real_velocity, "velocity");
      d.velocity_limits[j] = velocity_cap;
      velocity_joints += fmt::format("{}{}", velocity_joints.empty() ? "" : ", ", jt.name);
    }
  }
  const bool effort_set = t && t->has("effort_cap_nm"), velocity_set = t && t->has("velocity_cap_radps");
  if (!effort_joints.empty())
    d.warnings.push_back(fmt::format("placeholder effort limits (>= 1e4) on {} replaced by {:g} N m ({})", effort_joints,
                                     effort_cap, effort_set ? "[limits] effort_cap_nm" : "the largest real effort limit"));
  if (!velocity_joints.empty())
    d.warnings.push_back(fmt::format("placeholder velocity limits (>= 1e4) on {} replaced by {:g} rad/s ({})",
                                     velocity_joints, velocity_cap,
                                     velocity_set ? "[limits] velocity_cap_radps" : "the largest real velocity limit"));
}

// Contact geometry against the robot (home posture): each sole rectangle is a foot, so it holds its
// sole frame's origin (the point the kinematics puts on the ground), has a real area, does not reach
// under the other foot and is no longer or wider than the leg is long (a 3.8 m sole hung the walk:
// the support polygon and the ZMP limits stop meaning anything); the nominal ZMP lies in each foot's
// ZMP box. A declared [contact] is blamed at its keys, collision-box soles at the frames' keys.
constexpr double kMinSoleSide_m = 0.01;  // a foot is at least 1 cm each way (1e-9 m soles were accepted)

void checkContactGeometry(const io::ConfigTable& root, RobotDescription& d) {
  const RobotContact& c = d.contact;
  const char* side[2] = {"left", "right"};
  std::optional<io::ConfigTable> declared;
  if (c.source == RobotContact::Source::Declared) declared = root.optionalTable("contact");
  auto fail = [&](int foot, const char* axis, const std::string& why) {
    if (declared) declared->fail(fmt::format("{}_sole_{}", side[foot], axis), why);
    const io::ConfigTable ft = root.table("frames");
    const std::string key = fmt::format("{}_sole", side[foot]);
    throw io::ConfigError(ft.fileName(), ft.lineOf(key), 1, "contact",
                          fmt::format("the collision boxes of '{}' give a sole that {}", d.model.frame(foot == 0 ? d.frames.left_sole : d.frames.right_sole).name, why));
  };
  const double max_side_m = std::max(d.derived.com_height_m, kMinSoleSide_m);
  for (int f = 0; f < 2; ++f) {
    const SoleRectangle& r = c.sole[f];
    const std::string box = fmt::format("[{}, {}] x [{}, {}] m", r.x_min, r.x_max, r.y_min, r.y_max);
    for (const char* axis : {"x", "y"}) {
      const bool x = axis[0] == 'x';
      const double lo = x ? r.x_min : r.y_min, hi = x ? r.x_max : r.y_max;
      if (!(hi - lo >= kMinSoleSide_m))
        fail(f, axis, fmt::format("is {:g} m along {}: expected at least {:g} m (a sole with an area)", hi - lo, axis,
                                  kMinSoleSide_m));
      if (!(hi - lo <= max_side_m))
        fail(f, axis, fmt::format("is {:g} m along {}: expected at most the CoM height {:.3f} m (a foot, not a floor)",
                                  hi - lo, axis, d.derived.com_height_m));
      if (!(lo <= 0 && hi >= 0))
        fail(f, axis, fmt::format("{} does not contain the sole frame's origin (expected {}_min <= 0 <= {}_max)", box,
                                  axis, axis));
    }
  }
  // The two rectangles in the left sole frame at the home posture: the left one must stay on its side.
  RobotData data(d.model);
  basePoseFromFrame(d.model, data, d.home_posture, d.frames.left_sole, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d L = framePose(d.model, data, d.frames.left_sole);
  const Eigen::Isometry3d R = framePose(d.model, data, d.frames.right_sole);
  const double right_origin_y_m = (L.inverse() * R).translation().y();  // < 0: the right foot is to the right
  const double gap_m = (c.sole[0].y_min) - (right_origin_y_m + c.sole[1].y_max);
  if (!(gap_m > 0)) {
    const int f = c.sole[0].y_min < -c.sole[1].y_max ? 0 : 1;  // the one reaching further inwards
    fail(f, "y", fmt::format("reaches under the other foot at the home posture: the soles overlap by {:.4f} m in y (the "
                             "sole origins are {:.4f} m apart)", -gap_m, -right_origin_y_m));
  }
  // The nominal ZMP (left sole frame, y mirrored for the right) inside each foot's ZMP box (or sole).
  for (int f = 0; f < 2; ++f) {
    const SoleRectangle& b = c.zmp_box_declared ? c.zmp_box[f] : c.sole[f];
    const double x = c.zmp_offset.x(), y = f == 0 ? c.zmp_offset.y() : -c.zmp_offset.y();
    if (x >= b.x_min && x <= b.x_max && y >= b.y_min && y <= b.y_max) continue;
    const std::string why = fmt::format("({}, {}) m is outside the {} foot's {} [{}, {}] x [{}, {}] m: no ZMP plan can "
                                        "keep it", c.zmp_offset.x(), c.zmp_offset.y(), side[f],
                                        c.zmp_box_declared ? "ZMP box" : "sole", b.x_min, b.x_max, b.y_min, b.y_max);
    if (declared && declared->has("zmp_offset")) declared->fail("zmp_offset", why);
    if (declared && c.zmp_box_declared) declared->fail(fmt::format("{}_zmp_x", side[f]), "the nominal ZMP (its centre) " + why);
    fail(f, "x", "puts the nominal ZMP " + why);
  }
}

// Gait sizes from the robot's geometry (RobotGait documents each formula). The home posture gives the
// step width; the legs straight (all joints at 0) give the leg length.
// The iCub's reference sizes (0.20 m stance foot to new foot at 0.16 m width) allow 0.12 m forward per
// step on its 0.50 m leg.
constexpr double kForwardStepPerLegLength = 0.24;
constexpr double kStepWidthBand_m = 0.01;        // the planner may narrow a step by this much
constexpr double kInnerEdgeClearance_m = 0.02;   // ... never closer than this between the soles' inner edges
constexpr double kToeInClearance_m = 0.01;       // a turned foot's inner front corner from the other foot
constexpr double kMinTurnPerStep_deg = 5.0, kMaxTurnPerStep_deg = 30.0;

// `step_width_m`: the sole origins' distance at home, or the robot TOML's [gait] step_width_m (the
// sizes that follow from the width then follow from the given one).
RobotGait deriveGait(RobotDescription& d, double step_width_m) {
  RobotGait g;
  const RobotContact& c = d.contact;
  g.step_width_m = step_width_m;
  // Each sole's inner edge: y_min of the left sole (towards the right foot), y_max of the right one.
  const double inner_m = std::max(0.0, -c.sole[0].y_min) + std::max(0.0, c.sole[1].y_max);
  g.min_step_width_m = std::min(g.step_width_m, std::max(g.step_width_m - kStepWidthBand_m, inner_m + kInnerEdgeClearance_m));
  // The leg: from the sole up to the last leg joint before the base (the hip).
  RobotData zero(d.model);
  forwardKinematics(d.model, zero, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(d.model.nJoints()));
  const int sole_body = d.model.frame(d.frames.left_sole).body;
  int hip_body = -1;
  for (int b = sole_body; b > 0; b = d.model.body(b).parent) {
    const int j = d.model.body(b).joint;
    if (j >= 0 && d.joint_role[j] == JointRole::Leg) hip_body = b;
  }
  const Eigen::Vector3d p_sole = framePose(d.model, zero, d.frames.left_sole).translation();
  if (hip_body >= 0) {
    g.leg_length_m = (zero.p_WB[hip_body] - p_sole).norm();
  } else {
    // No joint group with role "leg": the CoM height stands in for the leg (with a warning).
    g.leg_length_m = d.derived.com_height_m;
    d.warnings.push_back("no joint group has role \"leg\" on the left sole's chain: the gait sizes take the CoM height "
                         "for the leg length");
  }
  g.max_step_length_m = std::hypot(g.step_width_m, kForwardStepPerLegLength * g.leg_length_m);
  const double front_m = std::max(std::abs(c.sole[0].x_max), std::abs(c.sole[1].x_max));
  const double room_m = g.step_width_m - inner_m - kToeInClearance_m;
  const double turn_deg = room_m > 0 && front_m > 0 ? std::asin(std::min(1.0, room_m / front_m)) / kDegToRad : 0.0;
  g.max_turn_per_step_deg = std::clamp(turn_deg, kMinTurnPerStep_deg, kMaxTurnPerStep_deg);
  g.source = "derived from the model";
  return g;
}

// [gait] of the robot TOML: any of the four sizes given by hand (a robot whose derived sizes do not suit
// it); the rest stay derived. Checked together as the planner will check them.
void loadGait(const io::ConfigTable& root, RobotDescription& d) {
  const auto t = root.optionalTable("gait");
  if (!t) return;
  t->rejectUnknownKeys({"step_width_m", "min_step_width_m", "max_step_length_m", "max_turn_per_step_deg"});
  RobotGait& g = d.derived.gait;
  if (t->has("step_width_m")) {  // the narrowest step, the step length and the turn follow the given width
    const std::vector<std::string> warnings = d.warnings;
    g = deriveGait(d, t->getDouble("step_width_m", io::Range::open(0.0, 2.0)));
    d.warnings = warnings;  // derived twice: keep one copy of its warnings
  }
  std::string given;
  auto read = [&](const char* key, double& value, io::Range range) {
    if (!t->has(key)) return;
    value = t->getDouble(key, range);
    given += fmt::format("{}{}", given.empty() ? "" : ", ", key);
  };
  read("step_width_m", g.step_width_m, io::Range::open(0.0, 2.0));
  read("min_step_width_m", g.min_step_width_m, io::Range::open(0.0, 2.0));
  read("max_step_length_m", g.max_step_length_m, io::Range::open(0.0, 2.0));
  read("max_turn_per_step_deg", g.max_turn_per_step_deg, io::Range{0.0, 90.0, true, false});
  if (given.empty()) return;
  g.source = fmt::format("[gait] {} of the robot TOML, the rest derived", given);
  if (!(g.min_step_width_m <= g.step_width_m))
    t->fail(t->has("min_step_width_m") ? "min_step_width_m" : "step_width_m",
            fmt::format("expected min_step_width_m ({:.4f} m) <= step_width_m ({:.4f} m)", g.min_step_width_m, g.step_width_m));
  if (!(g.step_width_m < g.max_step_length_m))
    t->fail(t->has("max_step_length_m") ? "max_step_length_m" : "step_width_m",
            fmt::format("expected step_width_m ({:.4f} m) < max_step_length_m ({:.4f} m)", g.step_width_m, g.max_step_length_m));
}

void derive(RobotDescription& d) {
  RobotData data(d.model);
  basePoseFromFrame(d.model, data, d.home_posture, d.frames.left_sole, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d L = framePose(d.model, data, d.frames.left_sole);
  const Eigen::Isometry3d R = framePose(d.model, data, d.frames.right_sole);
  const double ground = 0.5 * (L.translation().z() + R.translation().z());
  d.derived.mass_kg = d.model.totalMass();
  d.derived.com_height_m = centerOfMass(data).z() - ground;
  if (std::abs(L.translation().z() - R.translation().z()) > 0.005 || std::abs(R.linear()(2, 2) - 1.0) > 1e-3)
    d.warnings.push_back(fmt::format("the home posture does not put both soles flat on one plane (right sole {:.4f} m "
                                     "above the left): the robot will not stand level",
                                     R.translation().z() - L.translation().z()));
  if (d.derived.com_height_m > 0) d.derived.omega_radps = std::sqrt(RobotDerived::kGravity / d.derived.com_height_m);
  d.derived.gait = deriveGait(d, std::abs((L.inverse() * R).translation().y()));
}

}  // namespace

const char* roleName(JointRole role) {
  switch (role) {
    case JointRole::Leg: return "leg";
    case JointRole::Arm: return "arm";
    case JointRole::Torso: return "torso";
    case JointRole::Neck: return "neck";
    default: return "other";
  }
}

bool RobotDescription::hasRole(JointRole role) const {
  return std::find(joint_role.begin(), joint_role.end(), role) != joint_role.end();
}

RobotDescription RobotDescription::load(const std::filesystem::path& robot_toml) {
  const io::ConfigFile file = io::ConfigFile::load(robot_toml);
  const io::ConfigTable root = file.root();
  root.rejectUnknownKeys({"robot", "joints", "frames", "home_posture_deg", "contact", "joint_groups", "limits", "gait"});

  const io::ConfigTable robot = root.table("robot");
  robot.rejectUnknownKeys({"name", "urdf"});
  const std::string name = robot.getString("name");
  const std::filesystem::path urdf = robot.getPath("urdf");

  const io::ConfigTable joints = root.table("joints");
  joints.rejectUnknownKeys({"controlled", "locked_deg"});
  ModelOptions options;
  options.controlled_joints = joints.getStringArray("controlled");
  if (options.controlled_joints.empty()) joints.fail("controlled", "expected at least one controlled joint");
  if (auto locked = joints.optionalTable("locked_deg")) {
    for (const std::string& key : locked->keys())
      options.locked_joint_positions[key] = locked->getDouble(key, io::Range::between(-360, 360)) * kDegToRad;
  }

  const io::ConfigTable frames_t = root.table("frames");
  frames_t.rejectUnknownKeys({"left_sole", "right_sole", "left_hand", "right_hand", "head", "torso", "base"});
  std::vector<std::string> offset_keys;
  for (const char* key : kOffsetFrameKeys)
    if (isOffsetFrame(frames_t, key)) {
      options.added_frames.push_back(readFrameOffset(frames_t, key));
      offset_keys.push_back(key);
    }
  if (isOffsetFrame(frames_t, "base"))
    frames_t.fail("base", "expected the name of the URDF link of the floating base (it cannot be an offset frame)");

  // URDF problems are reported at the key that caused them.
  auto buildModel = [&]() -> RobotModel {
    if (!std::filesystem::exists(urdf)) robot.fail("urdf", fmt::format("file '{}' does not exist", urdf.string()));
    try {
      return RobotModel::fromUrdfFile(urdf, options);
    } catch (const ModelError& e) {
      const std::string what = e.what();
      if (what.find("controlled joint") != std::string::npos) joints.fail("controlled", what);
      if (what.find("locked joint") != std::string::npos) joints.fail("locked_deg", what);
      for (std::size_t k = 0; k < offset_keys.size(); ++k)
        if (what.find(fmt::format("added frame '{}'", options.added_frames[k].name)) != std::string::npos) {
          const io::ConfigTable o = frames_t.table(offset_keys[k]);
          if (what.find("no link named") != std::string::npos) o.fail("link", what);
          o.fail(o.has("name") ? "name" : "link", what);
        }
      robot.fail("urdf", what);
    }
  };
  RobotModel model = buildModel();

  RobotFrames frames;
  frames.left_sole = requireFrame(frames_t, model, "left_sole");
  frames.right_sole = requireFrame(frames_t, model, "right_sole");
  frames.left_hand = optionalFrame(frames_t, model, "left_hand");
  frames.right_hand = optionalFrame(frames_t, model, "right_hand");
  frames.head = optionalFrame(frames_t, model, "head");
  frames.torso = optionalFrame(frames_t, model, "torso");
  frames.base = requireFrame(frames_t, model, "base");
  if ((frames.left_hand < 0) != (frames.right_hand < 0))
    frames_t.fail(frames.left_hand < 0 ? "left_hand" : "right_hand", "missing: name both hand frames or neither");

  const io::ConfigTable home = root.table("home_posture_deg");
  Eigen::VectorXd home_posture(model.nJoints());
  for (const std::string& key : home.keys())
    if (model.findJoint(key) < 0) home.fail(key, "not a controlled joint");
  for (int j = 0; j < model.nJoints(); ++j) {
    const Joint& joint = model.joint(j);
    const double scale = joint.type == JointType::Revolute ? kDegToRad : 1.0;
    const double lo = joint.lower / scale, hi = joint.upper / scale;
    if (!home.has(joint.name)) home.fail(joint.name, "missing: every controlled joint needs a home position");
    home_posture[j] = home.getDouble(joint.name, io::Range::between(lo, hi)) * scale;
  }
  RobotContact contact = loadContact(root, model, frames);
  RobotDescription d{name, robot_toml, urdf, std::move(options), std::move(model), frames, home_posture,
                     contact, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  loadGroups(root, d);
  capLimits(root, d);
  derive(d);
  if (!(d.derived.com_height_m > 0.05))
    root.fail("home_posture_deg", fmt::format("the home posture puts the CoM {:.3f} m above the soles: expected a standing posture",
                              d.derived.com_height_m));
  checkContactGeometry(root, d);
  loadGait(root, d);
  try {
    d.toml_sha256 = io::sha256HexOfFile(robot_toml);
    d.urdf_sha256 = io::sha256HexOfFile(urdf);
  } catch (const std::runtime_error& e) {
    robot.fail("urdf", e.what());
  }
  if (d.frames.left_hand >= 0 && !d.hasRole(JointRole::Arm))
    d.warnings.push_back("hand frames named but no joint group has role \"arm\": the hand tasks are off");
  if (d.frames.head >= 0 && !d.hasRole(JointRole::Neck))
    d.warnings.push_back("no joint group has role \"neck\": the head (neck) task is off");
  if (d.frames.torso >= 0 && !d.hasRole(JointRole::Torso))
    d.warnings.push_back("no joint group has role \"torso\": the torso orientation task is off");
  return d;
}

}  // namespace telewalk::model
