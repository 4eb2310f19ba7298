#include "model/dynamics.hpp"

#include <cassert>

namespace telewalk::model {

namespace {

// Spatial cross products, (angular; linear) coordinates: motion x motion, motion x* force.
Vector6d crossMotion(const Vector6d& v, const Vector6d& m) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

Vector6d crossForce(const Vector6d& v, const Vector6d& f) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

// Body inertias about the origin of W, the joints' motion subspaces and the base's columns, from the
// configuration in `kin`. A body of mass m, centre c and rotational inertia I_c (W axes) has
//   [ I_c + m [c]x [c]x'   m [c]x ]
//   [ m [c]x'              m 1    ]
// (angular momentum about the origin; linear momentum) = that times (omega; v_origin).
void spatialQuantities(const RobotModel& model, const RobotData& kin, DynamicsData& dyn) {
  const auto& bodies = model.bodies();
  for (int b = 0; b < model.nBodies(); ++b) {
    const Body& body = bodies[b];
    const Eigen::Matrix3d& R = kin.R_WB[b];
    const Eigen::Vector3d c = kin.p_WB[b] + R * body.com_B;
    const Eigen::Matrix3d C = skew(c);
    Matrix6d& I = dyn.inertia_W[b];
    I.topLeftCorner<3, 3>().noalias() = R * body.inertia_com_B * R.transpose();
    I.topLeftCorner<3, 3>().noalias() += body.mass * C * C.transpose();
    I.topRightCorner<3, 3>() = body.mass * C;
    I.bottomLeftCorner<3, 3>() = body.mass * C.transpose();
    I.bottomRightCorner<3, 3>() = body.mass * Eigen::Matrix3d::Identity();
    if (b == 0) continue;
    const Eigen::Vector3d& a = kin.axis_W[b];
    Vector6d& S = dyn.motion_W[b];
    if (model.joints()[body.joint].type == JointType::Revolute) {
      S.head<3>() = a;
      S.tail<3>() = kin.p_WB[b].cross(a);  // the velocity of the point at the origin of W
    } else {
      S.head<3>().setZero();
      S.tail<3>() = a;
    }
  }
  Matrix6d& Sb = dyn.base_motion_W;
  Sb.setZero();
  Sb.bottomLeftCorner<3, 3>().setIdentity();  // v_B moves every point alike
  Sb.topRightCorner<3, 3>().setIdentity();    // omega_B about the base origin p_B:
  Sb.bottomRightCorner<3, 3>() = skew(kin.p_WB[0]);  // v_O = v_B + omega x (0 - p_B) = v_B + p_B x omega
}

}  // namespace

DynamicsData::DynamicsData(const RobotModel& model) {
  const std::size_t nb = static_cast<std::size_t>(model.nBodies());
  inertia_W.assign(nb, Matrix6d::Zero());
  composite_W.assign(nb, Matrix6d::Zero());
  motion_W.assign(nb, Vector6d::Zero());
  velocity_W.assign(nb, Vector6d::Zero());
  accel_W.assign(nb, Vector6d::Zero());
  force_W.assign(nb, Vector6d::Zero());
  zero_nu.setZero(model.nv());
}

void massMatrix(const RobotModel& model, const RobotData& kin, DynamicsData& dyn, Eigen::Ref<Eigen::MatrixXd> M) {
  assert(M.rows() == model.nv() && M.cols() == model.nv());
  spatialQuantities(model, kin, dyn);
  const auto& bodies = model.bodies();
  const int nb = model.nBodies();
  M.setZero();  // joints on different branches do not couple
  // Composite inertias, leaves first (a parent's index is below its children's).
  for (int b = 0; b < nb; ++b) dyn.composite_W[b] = dyn.inertia_W[b];
  for (int b = nb - 1; b > 0; --b) dyn.composite_W[bodies[b].parent] += dyn.composite_W[b];
  // Column of joint i: F = I^c_b S_b is the force that moving joint i alone needs; every joint on the
  // path to the base (and the base) sees it through its own subspace.
  for (int b = 1; b < nb; ++b) {
    const int i = 6 + bodies[b].joint;
    const Vector6d F = dyn.composite_W[b] * dyn.motion_W[b];
    M(i, i) = dyn.motion_W[b].dot(F);
    for (int a = bodies[b].parent; a > 0; a = bodies[a].parent) {
      const int j = 6 + bodies[a].joint;
      M(j, i) = M(i, j) = dyn.motion_W[a].dot(F);
    }
    M.block<6, 1>(0, i).noalias() = dyn.base_motion_W.transpose() * F;
    M.block<1, 6>(i, 0) = M.block<6, 1>(0, i).transpose();
  }
  M.topLeftCorner<6, 6>().noalias() = dyn.base_motion_W.transpose() * dyn.composite_W[0] * dyn.base_motion_W;
}

void inverseDynamics(const RobotModel& model, const RobotData& kin, DynamicsData& dyn,
                     const Eigen::Ref<const Eigen::VectorXd>& nu, const Eigen::Ref<const Eigen::VectorXd>& nu_dot,
                     double gravity_mps2, Eigen::Ref<Eigen::VectorXd> tau_full) {
  assert(nu.size() == model.nv() && nu_dot.size() == model.nv() && tau_full.size() == model.nv());
  spatialQuantities(model, kin, dyn);
  const auto& bodies = model.bodies();
  const int nb = model.nBodies();
  // The base: V = S_base nu_base; d/dt V = S_base nu_dot_base + (0; v_B x omega_B), since the omega
  // columns carry p_B, which moves at v_B. Gravity as an upward acceleration of the whole tree.
  const Eigen::Vector3d v_B = nu.head<3>(), w_B = nu.segment<3>(3);
  dyn.velocity_W[0].noalias() = dyn.base_motion_W * nu.head<6>();
  dyn.accel_W[0].noalias() = dyn.base_motion_W * nu_dot.head<6>();
  dyn.accel_W[0].tail<3>() += v_B.cross(w_B);
  dyn.accel_W[0][5] += gravity_mps2;
  for (int b = 1; b < nb; ++b) {
    const int p = bodies[b].parent;
    const int i = 6 + bodies[b].joint;
    const Vector6d& S = dyn.motion_W[b];
    dyn.velocity_W[b] = dyn.velocity_W[p] + S * nu[i];
    // S is fixed in the body: d/dt S = V_b x S.
    dyn.accel_W[b] = dyn.accel_W[p] + S * nu_dot[i] + crossMotion(dyn.velocity_W[b], S) * nu[i];
  }
  for (int b = 0; b < nb; ++b) {
    const Vector6d momentum = dyn.inertia_W[b] * dyn.velocity_W[b];
    dyn.force_W[b].noalias() = dyn.inertia_W[b] * dyn.accel_W[b];
    dyn.force_W[b] += crossForce(dyn.velocity_W[b], momentum);
  }
  for (int b = nb - 1; b > 0; --b) {
    dyn.force_W[bodies[b].parent] += dyn.force_W[b];
    tau_full[6 + bodies[b].joint] = dyn.motion_W[b].dot(dyn.force_W[b]);
  }
  tau_full.head<6>().noalias() = dyn.base_motion_W.transpose() * dyn.force_W[0];
}

void biasForces(const RobotModel& model, const RobotData& kin, DynamicsData& dyn,
                const Eigen::Ref<const Eigen::VectorXd>& nu, double gravity_mps2, Eigen::Ref<Eigen::VectorXd> h) {
  inverseDynamics(model, kin, dyn, nu, dyn.zero_nu, gravity_mps2, h);
}

}  // namespace telewalk::model
