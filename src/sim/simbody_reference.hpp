#pragma once
// Reference kinematics from Simbody, for cross-checking src/model. The Simbody system is built from
// the URDF itself, link by link (fixed and locked joints become Weld mobilizers), so it shares no
// merging code with RobotModel. Simbody stays behind this pimpl: the header is safe to include from
// C++20 code compiled with NDEBUG.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>

#include "model/robot_model.hpp"

namespace telewalk::sim {

class SimbodyReference {
 public:
  /// Builds from the same URDF and options as `model`; joint and velocity ordering follow `model`.
  SimbodyReference(const std::filesystem::path& urdf, const model::ModelOptions& options,
                   const model::RobotModel& model);
  ~SimbodyReference();
  SimbodyReference(const SimbodyReference&) = delete;
  SimbodyReference& operator=(const SimbodyReference&) = delete;

  /// Base pose, joint positions (model order) and optionally nu (mixed representation, model order).
  void setState(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s, const Eigen::VectorXd* nu = nullptr);

  int nBodies() const;  ///< Simbody mobilized bodies, ground excluded
  double totalMass() const;
  Eigen::Vector3d centerOfMass() const;
  Eigen::Isometry3d framePose(const std::string& link) const;
  /// 6 x nv, rows (linear; angular), columns in the model's nu order.
  Eigen::MatrixXd frameJacobian(const std::string& link) const;
  Eigen::MatrixXd comJacobian() const;  ///< 3 x nv
  /// J_dot nu of the link frame origin, (linear; angular). @pre setState with nu.
  Eigen::Matrix<double, 6, 1> frameBiasAcceleration(const std::string& link) const;
  Eigen::Vector3d comBiasAcceleration() const;
  /// Joint-space mass matrix (nv x nv, model order), from Simbody's calcM. @pre setState.
  Eigen::MatrixXd massMatrix() const;
  /// h = C(q, nu) nu + g(q) (nv, model order) under gravity g along -z of W: Simbody's residual force at
  /// zero acceleration with gravity applied to every body's mass centre. @pre setState with nu.
  Eigen::VectorXd biasForces(double gravity_mps2) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace telewalk::sim
