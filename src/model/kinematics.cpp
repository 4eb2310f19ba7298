#include "model/kinematics.hpp"

#include <cassert>

namespace telewalk::model {

RobotData::RobotData(const RobotModel& model) {
  const std::size_t nb = static_cast<std::size_t>(model.nBodies());
  R_WB.assign(nb, Eigen::Matrix3d::Identity());
  p_WB.assign(nb, Eigen::Vector3d::Zero());
  axis_W.assign(nb, Eigen::Vector3d::UnitZ());
  subtree_mass.assign(nb, 0.0);
  subtree_com_W.assign(nb, Eigen::Vector3d::Zero());
  omega_W.assign(nb, Eigen::Vector3d::Zero());
  v_origin_W.assign(nb, Eigen::Vector3d::Zero());
  alpha_bias_W.assign(nb, Eigen::Vector3d::Zero());
  a_bias_W.assign(nb, Eigen::Vector3d::Zero());
}

void forwardKinematics(const RobotModel& model, RobotData& data, const Eigen::Isometry3d& X_WB,
                       const Eigen::Ref<const Eigen::VectorXd>& s) {
  assert(s.size() == model.nJoints());
  const auto& bodies = model.bodies();
  const auto& joints = model.joints();
  const int nb = model.nBodies();
  data.R_WB[0] = X_WB.linear();
  data.p_WB[0] = X_WB.translation();
  for (int b = 1; b < nb; ++b) {
    const Body& body = bodies[b];
    const Joint& joint = joints[body.joint];
    const int p = body.parent;
    const Eigen::Matrix3d R_WJ = data.R_WB[p] * body.X_parent_joint.linear();
    const Eigen::Vector3d p_WJ = data.p_WB[p] + data.R_WB[p] * body.X_parent_joint.translation();
    const double q = s[body.joint];
    data.axis_W[b].noalias() = R_WJ * joint.axis;
    if (joint.type == JointType::Revolute) {
      data.R_WB[b].noalias() = R_WJ * Eigen::AngleAxisd(q, joint.axis).toRotationMatrix();
      data.p_WB[b] = p_WJ;
    } else {
      data.R_WB[b] = R_WJ;
      data.p_WB[b] = p_WJ + q * data.axis_W[b];
    }
  }
  // Subtree masses and centres, leaves first (parents precede children).
  for (int b = 0; b < nb; ++b) {
    data.subtree_mass[b] = bodies[b].mass;
    data.subtree_com_W[b] = bodies[b].mass * (data.p_WB[b] + data.R_WB[b] * bodies[b].com_B);
  }
  for (int b = nb - 1; b > 0; --b) {
    data.subtree_mass[bodies[b].parent] += data.subtree_mass[b];
    data.subtree_com_W[bodies[b].parent] += data.subtree_com_W[b];
  }
  for (int b = 0; b < nb; ++b)
    if (data.subtree_mass[b] > 0) data.subtree_com_W[b] /= data.subtree_mass[b];
  data.mass = data.subtree_mass[0];
  data.com_W = data.subtree_com_W[0];
  data.velocities_valid = false;
}

void forwardVelocities(const RobotModel& model, RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& nu) {
  assert(nu.size() == model.nv());
  const auto& bodies = model.bodies();
  const auto& joints = model.joints();
  data.v_origin_W[0] = nu.head<3>();
  data.omega_W[0] = nu.segment<3>(3);
  data.alpha_bias_W[0].setZero();  // mixed representation: nu_dot = 0 means no base acceleration
  data.a_bias_W[0].setZero();
  for (int b = 1; b < model.nBodies(); ++b) {
    const int p = bodies[b].parent;
    const Joint& joint = joints[bodies[b].joint];
    const double qd = nu[6 + bodies[b].joint];
    const Eigen::Vector3d& wp = data.omega_W[p];
    const Eigen::Vector3d r = data.p_WB[b] - data.p_WB[p];
    const Eigen::Vector3d& a = data.axis_W[b];
    // The axis is fixed in the parent, so d/dt a = wp x a.
    if (joint.type == JointType::Revolute) {
      data.omega_W[b] = wp + qd * a;
      data.v_origin_W[b] = data.v_origin_W[p] + wp.cross(r);
      data.alpha_bias_W[b] = data.alpha_bias_W[p] + wp.cross(qd * a);
      data.a_bias_W[b] = data.a_bias_W[p] + data.alpha_bias_W[p].cross(r) + wp.cross(wp.cross(r));
    } else {
      // r includes the slide; d/dt r = wp x r + qd a.
      data.omega_W[b] = wp;
      data.v_origin_W[b] = data.v_origin_W[p] + wp.cross(r) + qd * a;
      data.alpha_bias_W[b] = data.alpha_bias_W[p];
      data.a_bias_W[b] = data.a_bias_W[p] + data.alpha_bias_W[p].cross(r) + wp.cross(wp.cross(r)) +
                         2.0 * qd * wp.cross(a);
    }
  }
  data.velocities_valid = true;
}

Eigen::Isometry3d framePose(const RobotModel& model, const RobotData& data, int frame) {
  const Frame& f = model.frames()[frame];
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().noalias() = data.R_WB[f.body] * f.X_body_frame.linear();
  X.translation() = data.p_WB[f.body] + data.R_WB[f.body] * f.X_body_frame.translation();
  return X;
}

void frameJacobian(const RobotModel& model, const RobotData& data, int frame, Eigen::Ref<Eigen::MatrixXd> J) {
  assert(J.rows() == 6 && J.cols() == model.nv());
  const Frame& f = model.frames()[frame];
  const Eigen::Vector3d p_WF = data.p_WB[f.body] + data.R_WB[f.body] * f.X_body_frame.translation();
  J.setZero();
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -skew(p_WF - data.p_WB[0]);
  J.block<3, 3>(3, 3).setIdentity();
  for (int b = f.body; b > 0; b = model.bodies()[b].parent) {
    const int col = 6 + model.bodies()[b].joint;
    const Eigen::Vector3d& a = data.axis_W[b];
    if (model.joints()[model.bodies()[b].joint].type == JointType::Revolute) {
      J.block<3, 1>(0, col) = a.cross(p_WF - data.p_WB[b]);
      J.block<3, 1>(3, col) = a;
    } else {
      J.block<3, 1>(0, col) = a;
    }
  }
}

Eigen::Matrix<double, 6, 1> frameBiasAcceleration(const RobotModel& model, const RobotData& data, int frame) {
  assert(data.velocities_valid);
  const Frame& f = model.frames()[frame];
  const int b = f.body;
  const Eigen::Vector3d r = data.R_WB[b] * f.X_body_frame.translation();
  const Eigen::Vector3d& w = data.omega_W[b];
  Eigen::Matrix<double, 6, 1> out;
  out.head<3>() = data.a_bias_W[b] + data.alpha_bias_W[b].cross(r) + w.cross(w.cross(r));
  out.tail<3>() = data.alpha_bias_W[b];
  return out;
}

void comJacobian(const RobotModel& model, const RobotData& data, Eigen::Ref<Eigen::MatrixXd> J) {
  assert(J.rows() == 3 && J.cols() == model.nv());
  const double M = data.mass;
  J.setZero();
  if (!(M > 0)) return;
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(0, 3) = -skew(data.com_W - data.p_WB[0]);
  // A joint moves its whole subtree: d com = (m_sub / M) * (a x (c_sub - o)) qd.
  for (int b = 1; b < model.nBodies(); ++b) {
    const int col = 6 + model.bodies()[b].joint;
    const double share = data.subtree_mass[b] / M;
    const Eigen::Vector3d& a = data.axis_W[b];
    if (model.joints()[model.bodies()[b].joint].type == JointType::Revolute)
      J.col(col) = share * a.cross(data.subtree_com_W[b] - data.p_WB[b]);
    else
      J.col(col) = share * a;
  }
}

Eigen::Vector3d comBiasAcceleration(const RobotModel& model, const RobotData& data) {
  assert(data.velocities_valid);
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  if (!(data.mass > 0)) return acc;
  for (int b = 0; b < model.nBodies(); ++b) {
    const Body& body = model.bodies()[b];
    if (body.mass <= 0) continue;
    const Eigen::Vector3d r = data.R_WB[b] * body.com_B;
    const Eigen::Vector3d& w = data.omega_W[b];
    acc += body.mass * (data.a_bias_W[b] + data.alpha_bias_W[b].cross(r) + w.cross(w.cross(r)));
  }
  return acc / data.mass;
}

}  // namespace telewalk::model
