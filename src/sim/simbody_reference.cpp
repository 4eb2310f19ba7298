#include "sim/simbody_reference.hpp"

#include <Simbody.h>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <fstream>
#include <map>
#include <sstream>

namespace telewalk::sim {

namespace {

SimTK::Transform toTransform(const urdf::Pose& p) {
  // urdfdom quaternions are (x, y, z, w); SimTK's are (w, x, y, z).
  SimTK::Quaternion q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return SimTK::Transform(SimTK::Rotation(q), SimTK::Vec3(p.position.x, p.position.y, p.position.z));
}

// A rotation whose column `c` is the unit vector `axis`.
SimTK::Rotation alignAxis(const SimTK::UnitVec3& axis, SimTK::CoordinateAxis c) {
  return SimTK::Rotation(axis, c);
}

}  // namespace

struct SimbodyReference::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::State state;
  std::map<std::string, SimTK::MobilizedBodyIndex> link_body;
  SimTK::MobilizedBodyIndex base;
  std::vector<SimTK::MobilizedBodyIndex> joint_body;  // per model joint
  int nv = 0;
  std::vector<int> u_of_column;  // model nu column -> Simbody u index

  SimTK::MassProperties massProperties(const urdf::Link& link) {
    if (!link.inertial) return SimTK::MassProperties(0, SimTK::Vec3(0), SimTK::Inertia(0));
    const urdf::Inertial& in = *link.inertial;
    const SimTK::Transform X = toTransform(in.origin);
    SimTK::Mat33 I(in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz);
    const SimTK::Mat33 I_rot = X.R() * I * ~X.R();
    const SimTK::Inertia I_c(SymMat33FromMat(I_rot));
    // Simbody wants the inertia about the body origin.
    return SimTK::MassProperties(in.mass, X.p(), I_c.shiftFromMassCenter(X.p(), in.mass));
  }

  static SimTK::SymMat33 SymMat33FromMat(const SimTK::Mat33& m) {
    return SimTK::SymMat33(m(0, 0), m(1, 0), m(1, 1), m(2, 0), m(2, 1), m(2, 2));
  }

  void addChildren(const urdf::ModelInterface& urdf, const urdf::Link& link, SimTK::MobilizedBody& parent,
                   const model::ModelOptions& options, const model::RobotModel& model) {
    for (const auto& j : link.child_joints) {
      const urdf::LinkConstSharedPtr child = urdf.getLink(j->child_link_name);
      const SimTK::Body::Rigid body(massProperties(*child));
      const SimTK::Transform X_PJ = toTransform(j->parent_to_joint_origin_transform);
      SimTK::UnitVec3 axis(1, 0, 0);
      if (j->type != urdf::Joint::FIXED) axis = SimTK::UnitVec3(j->axis.x, j->axis.y, j->axis.z);
      const int idx = model.findJoint(j->name);
      SimTK::MobilizedBodyIndex mbx;
      if (idx >= 0 && j->type == urdf::Joint::PRISMATIC) {
        // Slider translates along x of F/M: rotate both frames so x is the URDF axis.
        const SimTK::Rotation R = alignAxis(axis, SimTK::XAxis);
        SimTK::MobilizedBody::Slider mb(parent, X_PJ * SimTK::Transform(R), body, SimTK::Transform(R));
        mbx = mb.getMobilizedBodyIndex();
      } else if (idx >= 0) {
        // Pin turns about z of F/M: rotate both frames so z is the URDF axis.
        const SimTK::Rotation R = alignAxis(axis, SimTK::ZAxis);
        SimTK::MobilizedBody::Pin mb(parent, X_PJ * SimTK::Transform(R), body, SimTK::Transform(R));
        mbx = mb.getMobilizedBodyIndex();
      } else {
        SimTK::Transform motion;
        if (j->type != urdf::Joint::FIXED) {
          auto it = options.locked_joint_positions.find(j->name);
          const double v = it == options.locked_joint_positions.end() ? 0.0 : it->second;
          if (j->type == urdf::Joint::PRISMATIC)
            motion = SimTK::Transform(SimTK::Vec3(axis) * v);
          else
            motion = SimTK::Transform(SimTK::Rotation(v, axis));
        }
        SimTK::MobilizedBody::Weld mb(parent, X_PJ * motion, body, SimTK::Transform());
        mbx = mb.getMobilizedBodyIndex();
      }
      if (idx >= 0) joint_body[idx] = mbx;
      link_body[child->name] = mbx;
      addChildren(urdf, *child, matter.updMobilizedBody(mbx), options, model);
    }
  }
};

SimbodyReference::SimbodyReference(const std::filesystem::path& urdf_path, const model::ModelOptions& options,
                                   const model::RobotModel& model)
    : impl_(std::make_unique<Impl>()) {
  std::ifstream in(urdf_path);
  std::stringstream ss;
  ss << in.rdbuf();
  urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(ss.str());
  if (!urdf) throw std::runtime_error(fmt::format("{}: cannot parse URDF", urdf_path.string()));
  Impl& I = *impl_;
  I.joint_body.resize(model.nJoints());
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  SimTK::MobilizedBody::Free base(I.matter.Ground(), SimTK::Transform(), SimTK::Body::Rigid(I.massProperties(*root)),
                                  SimTK::Transform());
  I.base = base.getMobilizedBodyIndex();
  I.link_body[root->name] = I.base;
  I.addChildren(*urdf, *root, base, options, model);
  I.system.realizeTopology();
  I.state = I.system.getDefaultState();
  I.system.realize(I.state, SimTK::Stage::Position);

  // Column map: model nu = (v, omega, s_dot); Simbody's Free u = (omega, v), both in Ground.
  I.nv = model.nv();
  I.u_of_column.resize(I.nv);
  const int u0 = base.getFirstUIndex(I.state);
  for (int k = 0; k < 3; ++k) {
    I.u_of_column[k] = u0 + 3 + k;
    I.u_of_column[3 + k] = u0 + k;
  }
  for (int j = 0; j < model.nJoints(); ++j)
    I.u_of_column[6 + j] = I.matter.getMobilizedBody(I.joint_body[j]).getFirstUIndex(I.state);
}

SimbodyReference::~SimbodyReference() = default;

int SimbodyReference::nBodies() const { return impl_->matter.getNumBodies() - 1; }

void SimbodyReference::setState(const Eigen::Isometry3d& X_WB, const Eigen::VectorXd& s, const Eigen::VectorXd* nu) {
  Impl& I = *impl_;
  const auto& R = X_WB.linear();
  SimTK::Mat33 Rm;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Rm(r, c) = R(r, c);
  const SimTK::Transform X(SimTK::Rotation(Rm, true),
                           SimTK::Vec3(X_WB.translation().x(), X_WB.translation().y(), X_WB.translation().z()));
  I.matter.getMobilizedBody(I.base).setQToFitTransform(I.state, X);
  for (std::size_t j = 0; j < I.joint_body.size(); ++j)
    I.matter.getMobilizedBody(I.joint_body[j]).setOneQ(I.state, 0, s[static_cast<int>(j)]);
  I.system.realize(I.state, SimTK::Stage::Position);
  SimTK::Vector u(I.state.getNU(), 0.0);
  if (nu)
    for (int c = 0; c < I.nv; ++c) u[I.u_of_column[c]] = (*nu)[c];
  I.state.updU() = u;
  I.system.realize(I.state, SimTK::Stage::Velocity);
}

double SimbodyReference::totalMass() const { return impl_->matter.calcSystemMass(impl_->state); }

Eigen::Vector3d SimbodyReference::centerOfMass() const {
  const SimTK::Vec3 c = impl_->matter.calcSystemMassCenterLocationInGround(impl_->state);
  return {c[0], c[1], c[2]};
}

Eigen::Isometry3d SimbodyReference::framePose(const std::string& link) const {
  const Impl& I = *impl_;
  const SimTK::Transform& X = I.matter.getMobilizedBody(I.link_body.at(link)).getBodyTransform(I.state);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = X.R().asMat33()(r, c);
    out.translation()[r] = X.p()[r];
  }
  return out;
}

Eigen::MatrixXd SimbodyReference::frameJacobian(const std::string& link) const {
  const Impl& I = *impl_;
  SimTK::Array_<SimTK::MobilizedBodyIndex> bodies(1, I.link_body.at(link));
  SimTK::Array_<SimTK::Vec3> stations(1, SimTK::Vec3(0));
  SimTK::Matrix J;
  I.matter.calcFrameJacobian(I.state, bodies, stations, J);  // rows (angular; linear), in Ground
  Eigen::MatrixXd out(6, I.nv);
  for (int c = 0; c < I.nv; ++c)
    for (int r = 0; r < 3; ++r) {
      out(r, c) = J(3 + r, I.u_of_column[c]);
      out(3 + r, c) = J(r, I.u_of_column[c]);
    }
  return out;
}

Eigen::MatrixXd SimbodyReference::comJacobian() const {
  const Impl& I = *impl_;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3, I.nv);
  const double M = totalMass();
  for (SimTK::MobilizedBodyIndex b(1); b < I.matter.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mb = I.matter.getMobilizedBody(b);
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(I.state);
    if (mp.getMass() <= 0) continue;
    SimTK::Matrix JS;
    I.matter.calcStationJacobian(I.state, SimTK::Array_<SimTK::MobilizedBodyIndex>(1, b),
                                 SimTK::Array_<SimTK::Vec3>(1, mp.getMassCenter()), JS);
    for (int c = 0; c < I.nv; ++c)
      for (int r = 0; r < 3; ++r) out(r, c) += mp.getMass() / M * JS(r, I.u_of_column[c]);
  }
  return out;
}

Eigen::Matrix<double, 6, 1> SimbodyReference::frameBiasAcceleration(const std::string& link) const {
  const Impl& I = *impl_;
  SimTK::Array_<SimTK::MobilizedBodyIndex> bodies(1, I.link_body.at(link));
  SimTK::Array_<SimTK::Vec3> stations(1, SimTK::Vec3(0));
  SimTK::Vector JDotu;
  I.matter.calcBiasForFrameJacobian(I.state, bodies, stations, JDotu);  // (angular; linear)
  Eigen::Matrix<double, 6, 1> out;
  for (int r = 0; r < 3; ++r) {
    out[r] = JDotu[3 + r];
    out[3 + r] = JDotu[r];
  }
  return out;
}

Eigen::Vector3d SimbodyReference::comBiasAcceleration() const {
  const Impl& I = *impl_;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  const double M = totalMass();
  for (SimTK::MobilizedBodyIndex b(1); b < I.matter.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mb = I.matter.getMobilizedBody(b);
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(I.state);
    if (mp.getMass() <= 0) continue;
    SimTK::Vector bias;
    I.matter.calcBiasForStationJacobian(I.state, SimTK::Array_<SimTK::MobilizedBodyIndex>(1, b),
                                        SimTK::Array_<SimTK::Vec3>(1, mp.getMassCenter()), bias);
    for (int r = 0; r < 3; ++r) acc[r] += mp.getMass() / M * bias[r];
  }
  return acc;
}

Eigen::MatrixXd SimbodyReference::massMatrix() const {
  const Impl& I = *impl_;
  SimTK::Matrix M;
  I.matter.calcM(I.state, M);
  Eigen::MatrixXd out(I.nv, I.nv);
  for (int r = 0; r < I.nv; ++r)
    for (int c = 0; c < I.nv; ++c) out(r, c) = M(I.u_of_column[r], I.u_of_column[c]);
  return out;
}

Eigen::VectorXd SimbodyReference::biasForces(double gravity_mps2) const {
  const Impl& I = *impl_;
  // Gravity as body forces at the body origins, in Ground: m g at the mass centre, its moment about the origin.
  SimTK::Vector_<SimTK::SpatialVec> body_forces(I.matter.getNumBodies(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  for (SimTK::MobilizedBodyIndex b(1); b < I.matter.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& mb = I.matter.getMobilizedBody(b);
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(I.state);
    const SimTK::Vec3 f(0, 0, -mp.getMass() * gravity_mps2);
    const SimTK::Vec3 r_W = mb.getBodyRotation(I.state) * mp.getMassCenter();
    body_forces[b] = SimTK::SpatialVec(r_W % f, f);
  }
  SimTK::Vector residual;
  I.matter.calcResidualForceIgnoringConstraints(I.state, SimTK::Vector(I.state.getNU(), 0.0), body_forces,
                                                SimTK::Vector(I.state.getNU(), 0.0), residual);
  Eigen::VectorXd out(I.nv);
  for (int c = 0; c < I.nv; ++c) out[c] = residual[I.u_of_column[c]];
  return out;
}

}  // namespace telewalk::sim
