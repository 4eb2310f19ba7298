#pragma once
// The robot as a floating-base kinematic tree, built once from a URDF and immutable afterwards.
//
// Conventions (SI units throughout):
//  - W is the inertial (world) frame, B the floating-base body frame (the URDF root link).
//  - Fixed URDF joints, and movable joints the controller does not drive ("locked" joints, welded at a
//    given value), are merged: the tree has one body per controlled joint plus the base, and every
//    URDF link becomes a Frame rigidly attached to one body.
//  - Joint positions s (size n = nJoints()) are in the order of ModelOptions::controlled_joints.
//  - Velocity nu (size nv = 6 + n) uses the "mixed" representation: nu = (v_B, omega_B, s_dot) with
//    v_B = d/dt p_WB (the base origin's velocity) and omega_B the base angular velocity, both
//    expressed in W. Frame Jacobians follow the same convention (see kinematics.hpp).
// Nothing here assumes a forward axis, a left/right naming or a particular root frame orientation.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace telewalk::model {

/// A URDF or model-building error; `what()` names the file and the offending element.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { Revolute, Prismatic };

/// One controlled joint, i.e. one degree of freedom of s.
struct Joint {
  std::string name;
  JointType type = JointType::Revolute;
  int body = -1;                ///< the body this joint moves (child side)
  Eigen::Vector3d axis;         ///< unit axis in the body frame (equal to the joint frame)
  double lower = 0, upper = 0;  ///< position limits [rad or m]; +-inf for continuous joints
  double velocity_limit = 0;    ///< [rad/s or m/s]; +inf when the URDF gives none
  double effort_limit = 0;      ///< [N m or N]; +inf when the URDF gives none
};

/// A rigid body of the merged tree. Body 0 is the floating base.
struct Body {
  std::string name;                 ///< URDF link whose frame is this body's frame
  int parent = -1;                  ///< -1 for the base
  int joint = -1;                   ///< index into joints(), -1 for the base
  Eigen::Isometry3d X_parent_joint = Eigen::Isometry3d::Identity();  ///< joint frame in the parent body
  double mass = 0;                  ///< [kg], merged links included
  Eigen::Vector3d com_B = Eigen::Vector3d::Zero();            ///< centre of mass in the body frame
  Eigen::Matrix3d inertia_com_B = Eigen::Matrix3d::Zero();    ///< rotational inertia about the CoM, body axes
};

/// A named frame (every URDF link, then ModelOptions::added_frames) rigidly attached to a body.
struct Frame {
  std::string name;
  int body = 0;
  Eigen::Isometry3d X_body_frame = Eigen::Isometry3d::Identity();
};

/// A primitive collision shape of the URDF, attached to a body (mesh collisions are counted, not kept).
struct CollisionShape {
  enum class Type { Box, Sphere, Cylinder };
  Type type = Type::Box;
  std::string link;  ///< URDF link it came from
  int body = 0;
  Eigen::Isometry3d X_body_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full extents; sphere: (r, 0, 0); cylinder: (r, length, 0)
};

/// A frame the URDF does not have, declared as a rigid offset from one of its links (a sole frame under
/// an ankle link, say): added to the model's frames after the URDF's own, so everything that takes a
/// frame index (kinematics, contact, plots, the view) treats it as a link frame.
struct FrameOffset {
  std::string name;
  std::string link;                                              ///< the URDF link it is fixed to
  Eigen::Isometry3d X_link_frame = Eigen::Isometry3d::Identity();  ///< the new frame in the link's frame
};

/// How to turn a URDF into the controller's model.
struct ModelOptions {
  /// Joints the controller drives, in the order of s. Empty: every movable URDF joint, in URDF
  /// traversal order.
  std::vector<std::string> controlled_joints;
  /// Values [rad or m] at which non-controlled movable joints are welded; absent joints use 0.
  std::map<std::string, double> locked_joint_positions;
  /// Frames added to the URDF's links, in this order (a name the URDF already has is refused).
  std::vector<FrameOffset> added_frames;
};

class RobotModel {
 public:
  /// Parses and builds. Throws ModelError naming the file and what is wrong (XML syntax with line,
  /// unknown joint names, unsupported joint types, a floating joint inside the tree, ...).
  static RobotModel fromUrdfFile(const std::filesystem::path& urdf, const ModelOptions& options = {});
  static RobotModel fromUrdfString(const std::string& xml, const ModelOptions& options = {},
                                   const std::string& source_name = "<string>");

  const std::string& name() const { return name_; }
  const std::string& sourceName() const { return source_; }
  int nJoints() const { return static_cast<int>(joints_.size()); }  ///< n
  int nv() const { return 6 + nJoints(); }                         ///< 6 + n
  int nBodies() const { return static_cast<int>(bodies_.size()); }
  int nFrames() const { return static_cast<int>(frames_.size()); }
  double totalMass() const { return total_mass_; }

  const std::vector<Joint>& joints() const { return joints_; }
  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Frame>& frames() const { return frames_; }
  const std::vector<CollisionShape>& collisionShapes() const { return collisions_; }
  int nMeshCollisions() const { return n_mesh_collisions_; }
  const Joint& joint(int i) const { return joints_.at(i); }
  const Body& body(int i) const { return bodies_.at(i); }
  const Frame& frame(int i) const { return frames_.at(i); }

  /// Index of a frame / joint by name, or -1.
  int findFrame(std::string_view name) const;
  int findJoint(std::string_view name) const;
  /// As find*, but throws ModelError listing close names when absent.
  int frameIndex(std::string_view name) const;
  int jointIndex(std::string_view name) const;

  /// Names of URDF joints that were locked (welded), with the value used.
  const std::map<std::string, double>& lockedJoints() const { return locked_; }
  /// Number of URDF links and joints before merging.
  int nUrdfLinks() const { return n_urdf_links_; }
  int nUrdfJoints() const { return n_urdf_joints_; }

  Eigen::VectorXd lowerLimits() const;
  Eigen::VectorXd upperLimits() const;
  Eigen::VectorXd velocityLimits() const;

 private:
  RobotModel() = default;
  friend class RobotModelBuilder;

  std::string name_, source_;
  std::vector<Joint> joints_;
  std::vector<Body> bodies_;   // topological order: parent index < child index
  std::vector<Frame> frames_;
  std::vector<CollisionShape> collisions_;
  int n_mesh_collisions_ = 0;
  std::map<std::string, double> locked_;
  double total_mass_ = 0;
  int n_urdf_links_ = 0, n_urdf_joints_ = 0;
};

}  // namespace telewalk::model
