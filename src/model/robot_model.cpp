#include "model/robot_model.hpp"

#include "model/urdf_checks.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>

namespace telewalk::model {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  // urdfdom stores quaternions as (x, y, z, w); Eigen's constructor takes (w, x, y, z).
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() << p.position.x, p.position.y, p.position.z;
  return X;
}

// Collects console_bridge messages (urdfdom reports its errors there) while a parse runs.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

std::mutex g_parse_mutex;  // console_bridge's handler is process-global

// Mass, first and second moments of merged links, all about and in one body frame.
struct MassAccumulator {
  double m = 0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();       // sum m_i c_i
  Eigen::Matrix3d I_O = Eigen::Matrix3d::Zero();     // inertia about the body origin

  void add(double mass, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c) {
    m += mass;
    h += mass * c;
    I_O += I_c + mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
};

}  // namespace

class RobotModelBuilder {
 public:
  RobotModelBuilder(const urdf::ModelInterface& urdf, const ModelOptions& options, std::string source, UrdfLines lines)
      : urdf_(urdf), options_(options), source_(std::move(source)), lines_(std::move(lines)) {}

  RobotModel build() {
    RobotModel m;
    m.name_ = urdf_.getName();
    m.source_ = source_;
    m.n_urdf_links_ = static_cast<int>(urdf_.links_.size());
    m.n_urdf_joints_ = static_cast<int>(urdf_.joints_.size());

    // Which joints are controlled, and where each sits in s.
    std::vector<std::string> controlled = options_.controlled_joints;
    if (controlled.empty()) collectMovable(urdf_.getRoot(), controlled);
    std::set<std::string> seen;
    for (std::size_t i = 0; i < controlled.size(); ++i) {
      const std::string& name = controlled[i];
      auto it = urdf_.joints_.find(name);
      if (it == urdf_.joints_.end())
        fail(fmt::format("controlled joint '{}' is not a joint of the URDF{}", name, suggest(name)));
      if (!seen.insert(name).second) fail(fmt::format("controlled joint '{}' is listed twice", name));
      const auto type = it->second->type;
      if (type == urdf::Joint::FIXED) failAt(name, fmt::format("controlled joint '{}' is a fixed joint", name));
      if (type == urdf::Joint::FLOATING || type == urdf::Joint::PLANAR)
        failAt(name, fmt::format("joint '{}': floating and planar joints inside the tree are not supported", name));
      index_of_[name] = static_cast<int>(i);
    }
    for (const auto& [name, value] : options_.locked_joint_positions) {
      auto it = urdf_.joints_.find(name);
      if (it == urdf_.joints_.end())
        fail(fmt::format("locked joint '{}' is not a joint of the URDF{}", name, suggest(name)));
      if (index_of_.count(name)) fail(fmt::format("joint '{}' is both controlled and locked", name));
      if (!std::isfinite(value)) fail(fmt::format("locked joint '{}': value is not finite", name));
    }
    m.joints_.resize(controlled.size());

    // Depth-first from the root: a new body at every controlled joint, everything else merged.
    const urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) fail("the URDF has no root link");
    Body base;
    base.name = root->name;
    m.bodies_.push_back(base);
    acc_.emplace_back();
    visitTree(m, root);
    m.locked_ = locked_;
    addOffsetFrames(m);

    for (std::size_t b = 0; b < m.bodies_.size(); ++b) {
      Body& body = m.bodies_[b];
      const MassAccumulator& a = acc_[b];
      body.mass = a.m;
      if (a.m > 0) {
        body.com_B = a.h / a.m;
        const Eigen::Vector3d& c = body.com_B;
        body.inertia_com_B = a.I_O - a.m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
        body.inertia_com_B = 0.5 * (body.inertia_com_B + body.inertia_com_B.transpose()).eval();
      }
      m.total_mass_ += body.mass;
    }
    if (!(m.total_mass_ > 0)) fail("no link has an <inertial> with mass: a robot needs mass > 0");
    for (std::size_t j = 0; j < m.joints_.size(); ++j)
      if (m.joints_[j].body < 0) fail(fmt::format("controlled joint '{}' is not reachable from the root", controlled[j]));
    return m;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw ModelError(fmt::format("{}: {}", source_, what)); }
  /// As fail, located at the line of the joint's element.
  [[noreturn]] void failAt(const std::string& joint, const std::string& what) const {
    throw ModelError(lines_.joint(source_, joint) + what);
  }

  std::string suggest(const std::string& name) const {
    std::vector<std::string> joints;
    for (const auto& [n, j] : urdf_.joints_) joints.push_back(n);
    return suggestAmong(name, joints);
  }
  static std::string suggestLink(const RobotModel& m, const std::string& name) {
    std::vector<std::string> links;
    for (const Frame& f : m.frames_) links.push_back(f.name);
    return suggestAmong(name, links);
  }
  // Offers the (at most four) names closest to `name`: one containing the other first, then the longest
  // common prefix (at least 4 characters) or a shared 4-character ending, which catches l_/r_ swaps,
  // typos at the end and a dropped suffix ("left_ankle_roll" for "left_ankle_roll_link").
  static std::string suggestAmong(const std::string& name, const std::vector<std::string>& names) {
    std::vector<std::pair<std::size_t, std::string>> scored;
    for (const std::string& n : names) {
      std::size_t common = 0;
      while (common < n.size() && common < name.size() && n[common] == name[common]) ++common;
      const bool contains = name.size() >= 4 && (n.find(name) != std::string::npos || name.find(n) != std::string::npos);
      const bool ending = n.size() > 4 && name.find(n.substr(n.size() - 4)) != std::string::npos;
      if (contains) scored.emplace_back(1000 + common, n);
      else if (common >= 4 || ending) scored.emplace_back(common, n);
    }
    std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    if (scored.empty()) return "";
    std::string s = " (did you mean";
    for (std::size_t i = 0; i < scored.size() && i < 4; ++i) s += fmt::format("{} '{}'", i ? "," : "", scored[i].second);
    return s + "?)";
  }

  // Depth first, children in URDF order, with an explicit stack (the depth is the input's).
  void collectMovable(const urdf::LinkConstSharedPtr& root, std::vector<std::string>& out) const {
    std::vector<const urdf::Joint*> stack;
    auto pushChildren = [&](const urdf::LinkConstSharedPtr& link) {
      if (!link) return;
      for (auto it = link->child_joints.rbegin(); it != link->child_joints.rend(); ++it) stack.push_back(it->get());
    };
    pushChildren(root);
    while (!stack.empty()) {
      const urdf::Joint* j = stack.back();
      stack.pop_back();
      if (j->type != urdf::Joint::FIXED && !options_.locked_joint_positions.count(j->name)) out.push_back(j->name);
      pushChildren(urdf_.getLink(j->child_link_name));
    }
  }

  void addInertial(const urdf::Link& link, int body, const Eigen::Isometry3d& X_body_link) {
    if (!link.inertial) return;
    const urdf::Inertial& in = *link.inertial;
    if (!std::isfinite(in.mass) || in.mass < 0) fail(fmt::format("link '{}': mass {} is not a finite non-negative number", link.name, in.mass));
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!I.allFinite()) fail(fmt::format("link '{}': inertia is not finite", link.name));
    const Eigen::Isometry3d X_body_inertial = X_body_link * toIsometry(in.origin);
    const Eigen::Matrix3d& R = X_body_inertial.linear();
    acc_[body].add(in.mass, X_body_inertial.translation(), R * I * R.transpose());
  }

  static void addCollisions(RobotModel& m, const urdf::Link& link, int body, const Eigen::Isometry3d& X_body_link) {
    for (const auto& c : link.collision_array) {
      if (!c || !c->geometry) continue;
      CollisionShape shape;
      shape.link = link.name;
      shape.body = body;
      shape.X_body_shape = X_body_link * toIsometry(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*c->geometry);
          shape.type = CollisionShape::Type::Box;
          shape.size << b.dim.x, b.dim.y, b.dim.z;
          break;
        }
        case urdf::Geometry::SPHERE:
          shape.type = CollisionShape::Type::Sphere;
          shape.size << static_cast<const urdf::Sphere&>(*c->geometry).radius, 0, 0;
          break;
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
          shape.type = CollisionShape::Type::Cylinder;
          shape.size << cy.radius, cy.length, 0;
          break;
        }
        default:
          ++m.n_mesh_collisions_;
          continue;
      }
      m.collisions_.push_back(shape);
    }
  }

  void addLink(RobotModel& m, const urdf::Link& link, int body, const Eigen::Isometry3d& X_body_link) {
    m.frames_.push_back(Frame{link.name, body, X_body_link});
    addInertial(link, body, X_body_link);
    addCollisions(m, link, body, X_body_link);
  }

  void addOffsetFrames(RobotModel& m) const {
    for (const FrameOffset& f : options_.added_frames) {
      if (f.name.empty()) fail("an added frame has an empty name");
      if (m.findFrame(f.name) >= 0)
        fail(fmt::format("added frame '{}': the model already has a frame of that name (a URDF link, or another "
                         "frame this robot TOML adds)", f.name));
      const int parent = m.findFrame(f.link);
      if (parent < 0) fail(fmt::format("added frame '{}': no link named '{}'{}", f.name, f.link, suggestLink(m, f.link)));
      if (!f.X_link_frame.matrix().allFinite()) fail(fmt::format("added frame '{}': the offset is not finite", f.name));
      const Frame& link = m.frames_[parent];
      m.frames_.push_back(Frame{f.name, link.body, link.X_body_frame * f.X_link_frame});
    }
  }

  // Depth first from the root (the order of bodies and frames), with an explicit stack of the joints
  // still to visit, so that a long chain in the input cannot overflow the call stack.
  void visitTree(RobotModel& m, const urdf::LinkConstSharedPtr& root) {
    struct Pending {
      const urdf::Joint* joint;
      int body;                     // body of the joint's parent link
      Eigen::Isometry3d X_body_link;  // parent link in that body
    };
    std::vector<Pending> stack;
    auto pushChildren = [&](const urdf::Link& link, int body, const Eigen::Isometry3d& X_body_link) {
      for (auto it = link.child_joints.rbegin(); it != link.child_joints.rend(); ++it)
        stack.push_back({it->get(), body, X_body_link});
    };
    addLink(m, *root, 0, Eigen::Isometry3d::Identity());
    pushChildren(*root, 0, Eigen::Isometry3d::Identity());
    while (!stack.empty()) {
      const Pending next = stack.back();
      stack.pop_back();
      const urdf::Joint& j = *next.joint;
      const urdf::LinkConstSharedPtr child = urdf_.getLink(j.child_link_name);
      if (!child) failAt(j.name, fmt::format("joint '{}' names a missing child link '{}'", j.name, j.child_link_name));
      int child_body = next.body;
      Eigen::Isometry3d X_body_child = Eigen::Isometry3d::Identity();
      const Eigen::Isometry3d X_link_joint = toIsometry(j.parent_to_joint_origin_transform);
      Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      auto ctl = index_of_.find(j.name);
      if (ctl != index_of_.end()) {
        if (axis.norm() < 1e-12) failAt(j.name, fmt::format("joint '{}' has a zero axis", j.name));
        axis.normalize();
        Body b;
        b.name = child->name;
        b.parent = next.body;
        b.joint = ctl->second;
        b.X_parent_joint = next.X_body_link * X_link_joint;
        child_body = static_cast<int>(m.bodies_.size());
        m.bodies_.push_back(b);
        acc_.emplace_back();
        Joint& jt = m.joints_[ctl->second];
        jt.name = j.name;
        jt.type = j.type == urdf::Joint::PRISMATIC ? JointType::Prismatic : JointType::Revolute;
        jt.body = child_body;
        jt.axis = axis;
        jt.lower = -kInf;
        jt.upper = kInf;
        jt.velocity_limit = kInf;
        jt.effort_limit = kInf;
        if (j.limits && j.type != urdf::Joint::CONTINUOUS) {
          jt.lower = j.limits->lower;
          jt.upper = j.limits->upper;
          if (!(jt.lower <= jt.upper))
            failAt(j.name, fmt::format("joint '{}': lower limit {} > upper limit {}", j.name, jt.lower, jt.upper));
        }
        if (j.limits && j.limits->velocity > 0) jt.velocity_limit = j.limits->velocity;
        if (j.limits && j.limits->effort > 0) jt.effort_limit = j.limits->effort;
      } else {
        // Merged: fixed, or a movable joint welded at its locked value.
        Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
        if (j.type != urdf::Joint::FIXED) {
          if (j.type == urdf::Joint::FLOATING || j.type == urdf::Joint::PLANAR)
            failAt(j.name, fmt::format("joint '{}': floating and planar joints inside the tree are not supported", j.name));
          auto lk = options_.locked_joint_positions.find(j.name);
          const double value = lk == options_.locked_joint_positions.end() ? 0.0 : lk->second;
          if (j.limits && j.type != urdf::Joint::CONTINUOUS && (value < j.limits->lower || value > j.limits->upper))
            failAt(j.name, fmt::format("locked joint '{}' at {}{} is outside its limits [{}, {}]", j.name, value,
                                       lk == options_.locked_joint_positions.end() ? " (not listed: locked at 0)" : "",
                                       j.limits->lower, j.limits->upper));
          locked_[j.name] = value;
          if (axis.norm() < 1e-12) failAt(j.name, fmt::format("joint '{}' has a zero axis", j.name));
          axis.normalize();
          if (j.type == urdf::Joint::PRISMATIC)
            motion.translation() = value * axis;
          else
            motion.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix();
        }
        X_body_child = next.X_body_link * X_link_joint * motion;
      }
      addLink(m, *child, child_body, X_body_child);
      pushChildren(*child, child_body, X_body_child);
    }
  }

  const urdf::ModelInterface& urdf_;
  const ModelOptions& options_;
  std::string source_;
  UrdfLines lines_;
  std::map<std::string, int> index_of_;
  std::map<std::string, double> locked_;
  std::vector<MassAccumulator> acc_;
};

RobotModel RobotModel::fromUrdfString(const std::string& xml, const ModelOptions& options,
                                      const std::string& source_name) {
  // urdfdom reports neither lines nor much detail for XML syntax errors, and drops elements whose
  // numbers do not parse: check the text and the elements first (urdf_checks.hpp).
  checkUrdfText(xml, source_name);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error())
    throw ModelError(fmt::format("{}:{}:{}: malformed XML: {}", source_name, doc.ErrorRow(), doc.ErrorCol(),
                                 doc.ErrorDesc()));
  UrdfLines lines = checkUrdfElements(doc, source_name);
  urdf::ModelInterfaceSharedPtr urdf;
  std::string messages;
  {
    std::lock_guard<std::mutex> lock(g_parse_mutex);
    CaptureHandler capture;
    console_bridge::useOutputHandler(&capture);
    urdf = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    messages = capture.messages;
  }
  if (!urdf)
    throw ModelError(fmt::format("{}: not a valid URDF: {}", source_name, messages.empty() ? "parse failed" : messages));
  return RobotModelBuilder(*urdf, options, source_name, std::move(lines)).build();
}

RobotModel RobotModel::fromUrdfFile(const std::filesystem::path& urdf, const ModelOptions& options) {
  // Only a regular file of bounded size is read (a folder reads as empty, /dev/zero never ends).
  std::error_code ec;
  if (std::filesystem::is_directory(urdf, ec))
    throw ModelError(fmt::format("{}: is a folder, expected a URDF file", urdf.string()));
  if (!std::filesystem::is_regular_file(urdf, ec))
    throw ModelError(fmt::format("{}: {}", urdf.string(), std::filesystem::exists(urdf, ec)
                                                            ? "not a regular file (a device or a pipe?), expected a URDF file"
                                                            : "cannot open URDF file: no such file"));
  const auto bytes = std::filesystem::file_size(urdf, ec);
  if (ec) throw ModelError(fmt::format("{}: cannot open URDF file: {}", urdf.string(), ec.message()));
  if (bytes > UrdfLimits::kMaxFileBytes)
    throw ModelError(fmt::format("{}: {} bytes is larger than the {} MiB accepted for a URDF", urdf.string(), bytes,
                                 UrdfLimits::kMaxFileBytes >> 20));
  std::ifstream in(urdf, std::ios::binary);
  if (!in) throw ModelError(fmt::format("{}: cannot open URDF file", urdf.string()));
  std::string text(static_cast<std::size_t>(bytes), '\0');
  in.read(text.data(), static_cast<std::streamsize>(bytes));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return fromUrdfString(text, options, urdf.string());
}

int RobotModel::findFrame(std::string_view name) const {
  for (int i = 0; i < nFrames(); ++i)
    if (frames_[i].name == name) return i;
  return -1;
}

int RobotModel::findJoint(std::string_view name) const {
  for (int i = 0; i < nJoints(); ++i)
    if (joints_[i].name == name) return i;
  return -1;
}

int RobotModel::frameIndex(std::string_view name) const {
  const int i = findFrame(name);
  if (i < 0) throw ModelError(fmt::format("{}: no frame (link) named '{}'", source_, name));
  return i;
}

int RobotModel::jointIndex(std::string_view name) const {
  const int i = findJoint(name);
  if (i < 0) throw ModelError(fmt::format("{}: no controlled joint named '{}'", source_, name));
  return i;
}

Eigen::VectorXd RobotModel::lowerLimits() const {
  Eigen::VectorXd v(nJoints());
  for (int i = 0; i < nJoints(); ++i) v[i] = joints_[i].lower;
  return v;
}
Eigen::VectorXd RobotModel::upperLimits() const {
  Eigen::VectorXd v(nJoints());
  for (int i = 0; i < nJoints(); ++i) v[i] = joints_[i].upper;
  return v;
}
Eigen::VectorXd RobotModel::velocityLimits() const {
  Eigen::VectorXd v(nJoints());
  for (int i = 0; i < nJoints(); ++i) v[i] = joints_[i].velocity_limit;
  return v;
}

}  // namespace telewalk::model
