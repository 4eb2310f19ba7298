#include "control/reduced/centroidal_mpc_problem.hpp"

#include "control/solver_config.hpp"
#include "io/config.hpp"
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace telewalk::control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// [v]x(a, b): the cross-product matrix, [v]x u = v x u.
double skew(const Eigen::Vector3d& v, int a, int b) {
  static constexpr int kSign[3][3] = {{0, -1, 1}, {1, 0, -1}, {-1, 1, 0}};
  static constexpr int kIndex[3][3] = {{0, 2, 1}, {2, 0, 0}, {1, 0, 0}};
  return kSign[a][b] * v(kIndex[a][b]);
}

Eigen::Matrix3d skewMatrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// The first two columns of R_z(yaw): d p_W / d delta for an offset delta in the sole frame.
Eigen::Matrix<double, 3, 2> planarRotation(double c, double s) {
  Eigen::Matrix<double, 3, 2> r;
  r << c, -s, s, c, 0.0, 0.0;
  return r;
}

bool allFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

std::string checkRange(const char* name, double v, double lo, double hi, bool lo_open) {
  if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo))
    return fmt::format("{}: expected in {}{}, {}], got {}", name, lo_open ? "(" : "[", lo, hi, v);
  return "";
}

}  // namespace

// --- options and model ---

std::string CentroidalMpcOptions::validate() const {
  std::string e;
  const auto check = [&](const char* name, double v, double lo, double hi, bool lo_open = false) {
    if (e.empty()) e = checkRange(name, v, lo, hi, lo_open);
  };
  check("knot_interval_s", knot_interval_s, 0.0, 1.0, true);
  check("horizon_knots", horizon_knots, 1, 200);
  check("adjustable_footsteps", adjustable_footsteps, 0, 2);
  for (int a = 0; a < 3; ++a) {
    check("com_weight", com_weight(a), 0.0, kInf);
    check("com_velocity_weight", com_velocity_weight(a), 0.0, kInf);
  }
  check("angular_momentum_weight", angular_momentum_weight, 0.0, kInf);
  // The forces need curvature of their own: in double support the dynamics leave a family of
  // force distributions with the same total wrench, and the QP subproblems would be singular.
  check("force_weight", force_weight, 0.0, kInf, true);
  check("force_rate_weight", force_rate_weight, 0.0, kInf);
  check("step_adjustment_weight", step_adjustment_weight, 0.0, kInf, true);
  check("min_normal_force_n", min_normal_force_n, 0.0, kInf);
  check("step_box_half_length_m", step_box_half_length_m, 0.0, 1.0);
  check("step_box_half_width_m", step_box_half_width_m, 0.0, 1.0);
  return e;
}

CentroidalMpcOptions CentroidalMpcOptions::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"knot_interval_s", "horizon_knots", "adjustable_footsteps", "com_weight", "com_velocity_weight",
                       "angular_momentum_weight", "force_weight", "force_rate_weight", "step_adjustment_weight",
                       "min_normal_force_n", "step_box_half_length_m", "step_box_half_width_m", "solver",
                       "solver_settings"});
  CentroidalMpcOptions o;
  o.knot_interval_s = t.getDouble("knot_interval_s", o.knot_interval_s, io::Range{0.0, 1.0, true, false});
  o.horizon_knots = static_cast<int>(t.getInt("horizon_knots", o.horizon_knots, io::Range::between(1, 200)));
  o.adjustable_footsteps =
      static_cast<int>(t.getInt("adjustable_footsteps", o.adjustable_footsteps, io::Range::between(0, 2)));
  const auto vector3 = [&](const char* key, Eigen::Vector3d& out) {
    if (!t.has(key)) return;
    const std::vector<double> v = t.getDoubleArray(key, 3, io::Range::nonNegative());
    out = Eigen::Vector3d(v[0], v[1], v[2]);
  };
  vector3("com_weight", o.com_weight);
  vector3("com_velocity_weight", o.com_velocity_weight);
  o.angular_momentum_weight = t.getDouble("angular_momentum_weight", o.angular_momentum_weight, io::Range::nonNegative());
  o.force_weight = t.getDouble("force_weight", o.force_weight, io::Range::positive());
  o.force_rate_weight = t.getDouble("force_rate_weight", o.force_rate_weight, io::Range::nonNegative());
  o.step_adjustment_weight = t.getDouble("step_adjustment_weight", o.step_adjustment_weight, io::Range::positive());
  o.min_normal_force_n = t.getDouble("min_normal_force_n", o.min_normal_force_n, io::Range::nonNegative());
  o.step_box_half_length_m = t.getDouble("step_box_half_length_m", o.step_box_half_length_m, io::Range::between(0.0, 1.0));
  o.step_box_half_width_m = t.getDouble("step_box_half_width_m", o.step_box_half_width_m, io::Range::between(0.0, 1.0));
  if (t.has("solver")) o.solver = t.getString("solver");
  if (auto s = t.optionalTable("solver_settings")) o.solver_settings = solverSettingsFromConfig(*s);
  try {
    (void)nlp::makeNlpSolver(o.solver, o.solver_settings);  // validates the name and the settings
  } catch (const std::invalid_argument& e) {
    t.fail(t.has("solver_settings") ? "solver_settings" : "solver", e.what());
  }
  return o;
}

CentroidalModel CentroidalModel::fromSoleRectangles(double mass_kg, double friction, const Eigen::Vector2d& left_x,
                                                    const Eigen::Vector2d& left_y, const Eigen::Vector2d& right_x,
                                                    const Eigen::Vector2d& right_y) {
  CentroidalModel m;
  m.mass_kg = mass_kg;
  m.friction = friction;
  const auto rectangle = [](const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
    return std::array<Eigen::Vector2d, 4>{Eigen::Vector2d(x(0), y(0)), Eigen::Vector2d(x(1), y(0)),
                                          Eigen::Vector2d(x(1), y(1)), Eigen::Vector2d(x(0), y(1))};
  };
  m.corners_S = {rectangle(left_x, left_y), rectangle(right_x, right_y)};
  return m;
}

std::string CentroidalModel::validate() const {
  std::string e = checkRange("mass_kg", mass_kg, 0.0, 1e4, true);
  if (e.empty()) e = checkRange("friction", friction, 0.0, 10.0, true);
  if (e.empty()) e = checkRange("gravity_m_s2", gravity_m_s2, 0.0, 100.0, true);
  for (std::size_t f = 0; f < corners_S.size() && e.empty(); ++f) {
    Eigen::Vector2d lo = corners_S[f][0], hi = corners_S[f][0];
    for (const Eigen::Vector2d& c : corners_S[f]) {
      if (e.empty() && (!c.allFinite() || c.cwiseAbs().maxCoeff() > 1.0))
        e = fmt::format("corners_S: expected finite and within 1 m of the sole frame, got ({}, {})", c.x(), c.y());
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    if (e.empty() && ((hi - lo).minCoeff() <= 0.0))
      e = fmt::format("corners_S: the {} sole's corners span no area", f == 0 ? "left" : "right");
  }
  return e;
}

void CentroidalMpcInput::resize(int horizon_knots) {
  com_reference_W.assign(static_cast<std::size_t>(horizon_knots) + 1, Eigen::Vector3d::Zero());
  com_velocity_reference_W.assign(static_cast<std::size_t>(horizon_knots) + 1, Eigen::Vector3d::Zero());
  footsteps.resize(2);
  footsteps[0].foot = Foot::Left;
  footsteps[1].foot = Foot::Right;
  contact.assign(static_cast<std::size_t>(horizon_knots), std::array<int, 2>{0, 1});
}

// --- the problem ---

CentroidalMpcProblem::CentroidalMpcProblem(const CentroidalMpcOptions& options, const CentroidalModel& model)
    : options_(options), model_(model) {
  if (const std::string e = options.validate(); !e.empty()) throw std::invalid_argument("centroidal_mpc: " + e);
  if (const std::string e = model.validate(); !e.empty()) throw std::invalid_argument("centroidal_mpc model: " + e);
  N_ = options.horizon_knots;
  S_ = options.adjustable_footsteps;
  n_ = kKnotStride * N_ + kStateSize + 2 * S_;
  m_ = kStateSize + kRowsPerKnot * N_;
  knot_feet_.assign(static_cast<std::size_t>(N_), {});
  slot_footstep_.assign(static_cast<std::size_t>(S_), -1);
  zero_x_.setZero(n_);
  zero_y_.setZero(m_);
  input_.resize(N_);
  // Count the triplets once by visiting them.
  int count = 0;
  visitJacobian(zero_x_, [&](int, int, double) { ++count; });
  jacobian_nonzeros_ = count;
  residual_jacobian_nonzeros_ = 0;
  visitResiduals(zero_x_, [&](int, double, int, double, int j2, double) { residual_jacobian_nonzeros_ += j2 >= 0 ? 2 : 1; });
  count = 0;
  visitConstraintHessian(zero_y_, [&](int, int, double) { ++count; });
  constraint_hessian_nonzeros_ = count;
  residual_jacobian_values_.setZero(residual_jacobian_nonzeros_);

  CentroidalMpcInput standing;
  standing.resize(N_);
  standing.footsteps[0].position_W = Eigen::Vector3d(0.0, 0.1, 0.0);
  standing.footsteps[1].position_W = Eigen::Vector3d(0.0, -0.1, 0.0);
  input_.footsteps.reserve(static_cast<std::size_t>(2 * N_ + 4));  // a plan this long fits without allocating
  if (const std::string e = setInput(standing); !e.empty()) throw std::logic_error("centroidal_mpc: " + e);

  nlp::NlpStructure s;
  s.dimensions = dimensions();
  s.residual_rows.resize(residual_jacobian_nonzeros_);
  s.residual_cols.resize(residual_jacobian_nonzeros_);
  residualJacobianStructure(s.residual_rows, s.residual_cols);
  cost_hessian_.build(s);
}

int CentroidalMpcProblem::residualCount() const { return 9 * N_ + kForceSize * N_ + kForceSize * (N_ - 1) + 2 * S_; }

std::string CentroidalMpcProblem::setInput(const CentroidalMpcInput& in) {
  const auto N = static_cast<std::size_t>(N_);
  if (in.com_reference_W.size() != N + 1 || in.com_velocity_reference_W.size() != N + 1)
    return fmt::format("com references: expected {} knots, got {} and {}", N + 1, in.com_reference_W.size(),
                       in.com_velocity_reference_W.size());
  if (in.contact.size() != N) return fmt::format("contact: expected {} knots, got {}", N, in.contact.size());
  if (in.footsteps.size() > static_cast<std::size_t>(kMaxFootsteps))
    return fmt::format("{} footsteps, at most {}", in.footsteps.size(), kMaxFootsteps);
  if (!allFinite(in.com_W) || !allFinite(in.com_velocity_W) || !allFinite(in.angular_momentum_W))
    return "the measured state is not finite";
  for (std::size_t k = 0; k <= N; ++k)
    if (!allFinite(in.com_reference_W[k]) || !allFinite(in.com_velocity_reference_W[k]))
      return fmt::format("com reference at knot {} is not finite", k);
  int adjustable = 0;
  for (std::size_t j = 0; j < in.footsteps.size(); ++j) {
    const CentroidalFootstep& f = in.footsteps[j];
    if (!allFinite(f.position_W) || !std::isfinite(f.yaw_rad)) return fmt::format("footstep {} is not finite", j);
    if (f.adjustable) ++adjustable;
  }
  if (adjustable > S_)
    return fmt::format("{} adjustable footsteps, the problem has {} slots (adjustable_footsteps)", adjustable, S_);
  for (std::size_t k = 0; k < N; ++k)
    for (int foot = 0; foot < 2; ++foot) {
      const int j = in.contact[k][static_cast<std::size_t>(foot)];
      if (j < -1 || j >= static_cast<int>(in.footsteps.size()))
        return fmt::format("contact at knot {}: footstep {} out of range (-1..{})", k, j,
                           static_cast<int>(in.footsteps.size()) - 1);
      if (j >= 0 && static_cast<int>(in.footsteps[static_cast<std::size_t>(j)].foot) != foot)
        return fmt::format("contact at knot {}: footstep {} is not on the {} foot", k, j, foot == 0 ? "left" : "right");
    }

  input_ = in;  // sizes unchanged (or within the reserved capacity): no allocation
  std::fill(slot_footstep_.begin(), slot_footstep_.end(), -1);
  std::array<int, kMaxFootsteps> slot_of{};  // footstep -> slot
  const int footsteps = static_cast<int>(in.footsteps.size());
  for (int j = 0, slot = 0; j < footsteps; ++j) {
    const int s = in.footsteps[static_cast<std::size_t>(j)].adjustable ? slot++ : -1;
    slot_of[static_cast<std::size_t>(j)] = s;
    if (s >= 0) slot_footstep_[static_cast<std::size_t>(s)] = j;
  }
  const double weight_n = model_.mass_kg * model_.gravity_m_s2;
  for (std::size_t k = 0; k < N; ++k) {
    const int feet = (in.contact[k][0] >= 0 ? 1 : 0) + (in.contact[k][1] >= 0 ? 1 : 0);
    for (int foot = 0; foot < 2; ++foot) {
      KnotFoot& kf = knot_feet_[k][static_cast<std::size_t>(foot)];
      kf = KnotFoot{};
      const int j = in.contact[k][static_cast<std::size_t>(foot)];
      if (j < 0) continue;
      const CentroidalFootstep& f = in.footsteps[static_cast<std::size_t>(j)];
      kf.footstep = j;
      kf.slot = slot_of[static_cast<std::size_t>(j)];
      kf.cos_yaw = std::cos(f.yaw_rad);
      kf.sin_yaw = std::sin(f.yaw_rad);
      const Eigen::Matrix<double, 3, 2> R = planarRotation(kf.cos_yaw, kf.sin_yaw);
      for (int i = 0; i < kCorners; ++i)
        kf.corner_W[static_cast<std::size_t>(i)] =
            f.position_W + R * model_.corners_S[static_cast<std::size_t>(foot)][static_cast<std::size_t>(i)];
      kf.nominal_fz = weight_n / (kCorners * feet);
    }
  }
  // The residual Jacobian is constant for a given schedule: written here once per input.
  int e = 0;
  visitResiduals(zero_x_, [&](int, double, int, double v1, int j2, double v2) {
    residual_jacobian_values_(e++) = v1;
    if (j2 >= 0) residual_jacobian_values_(e++) = v2;
  });
  return "";
}

Eigen::Vector3d CentroidalMpcProblem::cornerPosition(const Eigen::VectorXd& x, int k, int foot, int corner) const {
  const KnotFoot& kf = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)];
  Eigen::Vector3d p = kf.corner_W[static_cast<std::size_t>(corner)];
  if (kf.slot >= 0) p += planarRotation(kf.cos_yaw, kf.sin_yaw) * x.segment<2>(stepIndex(kf.slot));
  return p;
}

nlp::NlpDimensions CentroidalMpcProblem::dimensions() const {
  nlp::NlpDimensions d;
  d.variables = n_;
  d.constraints = m_;
  d.jacobian_nonzeros = jacobian_nonzeros_;
  d.hessian = nlp::HessianSource::Exact;
  d.hessian_nonzeros = cost_hessian_.nonzeros() + constraint_hessian_nonzeros_;
  d.residuals = residualCount();
  d.residual_jacobian_nonzeros = residual_jacobian_nonzeros_;
  return d;
}

void CentroidalMpcProblem::bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu,
                                  Eigen::Ref<Eigen::VectorXd> gl, Eigen::Ref<Eigen::VectorXd> gu) const {
  xl.setConstant(-kInf);
  xu.setConstant(kInf);
  for (int k = 0; k < N_; ++k)
    for (int foot = 0; foot < 2; ++foot) {
      const bool contact = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)].footstep >= 0;
      for (int i = 0; i < kCorners; ++i) {
        const int f = forceIndex(k, foot, i);
        if (contact) {
          xl(f + 2) = options_.min_normal_force_n;
        } else {
          xl.segment<3>(f).setZero();
          xu.segment<3>(f).setZero();
        }
        const int r = frictionRow(k, foot, i);
        gl.segment<4>(r).setConstant(contact ? 0.0 : -kInf);
        gu.segment<4>(r).setConstant(kInf);
      }
    }
  for (int s = 0; s < S_; ++s) {
    const int j = stepIndex(s);
    const bool used = slot_footstep_[static_cast<std::size_t>(s)] >= 0;
    xl(j) = used ? -options_.step_box_half_length_m : 0.0;
    xu(j) = used ? options_.step_box_half_length_m : 0.0;
    xl(j + 1) = used ? -options_.step_box_half_width_m : 0.0;
    xu(j + 1) = used ? options_.step_box_half_width_m : 0.0;
  }
  gl.head<3>() = input_.com_W;
  gl.segment<3>(3) = input_.com_velocity_W;
  gl.segment<3>(6) = input_.angular_momentum_W;
  gu.head<9>() = gl.head<9>();
  const double dt = options_.knot_interval_s;
  const Eigen::Vector3d gravity(0.0, 0.0, -model_.gravity_m_s2);
  for (int k = 0; k < N_; ++k) {
    const int r = dynamicsRow(k);
    gl.segment<3>(r) = 0.5 * dt * dt * gravity;
    gl.segment<3>(r + 3) = dt * gravity;
    gl.segment<3>(r + 6).setZero();
    gu.segment<9>(r) = gl.segment<9>(r);
  }
}

template <class Emit>
void CentroidalMpcProblem::visitJacobian(const Eigen::VectorXd& x, Emit&& emit) const {
  const double dt = options_.knot_interval_s, m = model_.mass_kg, mu = model_.friction;
  for (int i = 0; i < kStateSize; ++i) emit(i, i, 1.0);
  for (int k = 0; k < N_; ++k) {
    const int r = dynamicsRow(k), s = stateIndex(k), next = stateIndex(k + 1);
    for (int a = 0; a < 3; ++a) {  // CoM position rows
      emit(r + a, next + a, 1.0);
      emit(r + a, s + a, -1.0);
      emit(r + a, s + 3 + a, -dt);
      for (int foot = 0; foot < 2; ++foot)
        for (int i = 0; i < kCorners; ++i) emit(r + a, forceIndex(k, foot, i) + a, -0.5 * dt * dt / m);
    }
    for (int a = 0; a < 3; ++a) {  // CoM velocity rows
      emit(r + 3 + a, next + 3 + a, 1.0);
      emit(r + 3 + a, s + 3 + a, -1.0);
      for (int foot = 0; foot < 2; ++foot)
        for (int i = 0; i < kCorners; ++i) emit(r + 3 + a, forceIndex(k, foot, i) + a, -dt / m);
    }
    // Angular momentum rows: g_L = L_k+1 - L_k - dT sum_i (p_i - c_k) x f_i.
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    for (int foot = 0; foot < 2; ++foot)
      for (int i = 0; i < kCorners; ++i) total += x.segment<3>(forceIndex(k, foot, i));
    for (int a = 0; a < 3; ++a) {
      emit(r + 6 + a, next + 6 + a, 1.0);
      emit(r + 6 + a, s + 6 + a, -1.0);
      // d/dc_k of -(p - c) x f = -[F]x: d(r x f)/dr = -[f]x, dr/dc = -I.
      for (int b = 0; b < 3; ++b)
        if (b != a) emit(r + 6 + a, s + b, -dt * skew(total, a, b));
      for (int foot = 0; foot < 2; ++foot)
        for (int i = 0; i < kCorners; ++i) {
          const Eigen::Vector3d lever = cornerPosition(x, k, foot, i) - x.segment<3>(s);
          for (int b = 0; b < 3; ++b)
            if (b != a) emit(r + 6 + a, forceIndex(k, foot, i) + b, -dt * skew(lever, a, b));
        }
    }
    for (int slot = 0; slot < S_; ++slot) {
      // d/d delta of -dT (p(delta) - c) x f = dT [f]x R2, summed over the corners on this slot.
      Eigen::Matrix<double, 3, 2> block = Eigen::Matrix<double, 3, 2>::Zero();
      for (int foot = 0; foot < 2; ++foot) {
        const KnotFoot& kf = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)];
        if (kf.slot != slot) continue;
        Eigen::Vector3d force = Eigen::Vector3d::Zero();
        for (int i = 0; i < kCorners; ++i) force += x.segment<3>(forceIndex(k, foot, i));
        block += dt * skewMatrix(force) * planarRotation(kf.cos_yaw, kf.sin_yaw);
      }
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 2; ++b) emit(r + 6 + a, stepIndex(slot) + b, block(a, b));
    }
    // Friction pyramid facets mu f_z -+ t'f >= 0 in the sole axes of the footstep.
    for (int foot = 0; foot < 2; ++foot) {
      const KnotFoot& kf = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)];
      const double t[2][2] = {{kf.cos_yaw, kf.sin_yaw}, {-kf.sin_yaw, kf.cos_yaw}};
      for (int i = 0; i < kCorners; ++i) {
        const int row = frictionRow(k, foot, i), f = forceIndex(k, foot, i);
        for (int facet = 0; facet < 4; ++facet) {
          const double sign = facet % 2 == 0 ? -1.0 : 1.0;
          const double* tangent = t[facet / 2];
          emit(row + facet, f, sign * tangent[0]);
          emit(row + facet, f + 1, sign * tangent[1]);
          emit(row + facet, f + 2, mu);
        }
      }
    }
  }
}

// emit(residual, value, col1, d r / d col1, col2 (-1: none), d r / d col2), in residual order.
template <class Emit>
void CentroidalMpcProblem::visitResiduals(const Eigen::VectorXd& x, Emit&& emit) const {
  int e = 0;
  for (int k = 1; k <= N_; ++k) {
    const int s = stateIndex(k);
    const auto& c_ref = input_.com_reference_W[static_cast<std::size_t>(k)];
    const auto& v_ref = input_.com_velocity_reference_W[static_cast<std::size_t>(k)];
    for (int a = 0; a < 3; ++a) {
      const double w = std::sqrt(options_.com_weight(a));
      emit(e++, w * (x(s + a) - c_ref(a)), s + a, w, -1, 0.0);
    }
    for (int a = 0; a < 3; ++a) {
      const double w = std::sqrt(options_.com_velocity_weight(a));
      emit(e++, w * (x(s + 3 + a) - v_ref(a)), s + 3 + a, w, -1, 0.0);
    }
    const double w_l = std::sqrt(options_.angular_momentum_weight);
    for (int a = 0; a < 3; ++a) emit(e++, w_l * x(s + 6 + a), s + 6 + a, w_l, -1, 0.0);
  }
  const double w_f = std::sqrt(options_.force_weight);
  for (int k = 0; k < N_; ++k)
    for (int foot = 0; foot < 2; ++foot) {
      const double fz = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)].nominal_fz;
      for (int i = 0; i < kCorners; ++i) {
        const int f = forceIndex(k, foot, i);
        emit(e++, w_f * x(f), f, w_f, -1, 0.0);
        emit(e++, w_f * x(f + 1), f + 1, w_f, -1, 0.0);
        emit(e++, w_f * (x(f + 2) - fz), f + 2, w_f, -1, 0.0);
      }
    }
  for (int k = 1; k < N_; ++k)
    for (int foot = 0; foot < 2; ++foot) {
      // Smoothness only while the foot stays on one footstep: a lift-off or touchdown is a jump.
      const int now = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)].footstep;
      const int before = knot_feet_[static_cast<std::size_t>(k - 1)][static_cast<std::size_t>(foot)].footstep;
      const double w = now >= 0 && now == before ? std::sqrt(options_.force_rate_weight) : 0.0;
      for (int i = 0; i < kCorners; ++i)
        for (int a = 0; a < 3; ++a) {
          const int f = forceIndex(k, foot, i) + a, f_before = forceIndex(k - 1, foot, i) + a;
          emit(e++, w * (x(f) - x(f_before)), f_before, -w, f, w);
        }
    }
  const double w_s = std::sqrt(options_.step_adjustment_weight);
  for (int slot = 0; slot < S_; ++slot)
    for (int b = 0; b < 2; ++b) emit(e++, w_s * x(stepIndex(slot) + b), stepIndex(slot) + b, w_s, -1, 0.0);
}

// emit(row, col, value) of sum_i y_i hess g_i, lower triangle: only the angular-momentum rows curve.
template <class Emit>
void CentroidalMpcProblem::visitConstraintHessian(const Eigen::VectorXd& y_g, Emit&& emit) const {
  const double dt = options_.knot_interval_s;
  for (int k = 0; k < N_; ++k) {
    const Eigen::Vector3d y = y_g.segment<3>(dynamicsRow(k) + 6);
    const int s = stateIndex(k);
    // y'(-dT (p - c) x f) = -dT f'(y x (p - c)): d2/df dc = dT [y]x, d2/df d delta = -dT [y]x R2.
    for (int foot = 0; foot < 2; ++foot) {
      const KnotFoot& kf = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)];
      for (int i = 0; i < kCorners; ++i) {
        const int f = forceIndex(k, foot, i);
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            if (a != b) emit(f + a, s + b, dt * skew(y, a, b));
      }
      for (int slot = 0; slot < S_; ++slot) {
        // (delta, f) block, delta after f in the layout: dT R2' [y]x.
        Eigen::Matrix<double, 2, 3> block = Eigen::Matrix<double, 2, 3>::Zero();
        if (kf.slot == slot) block = dt * planarRotation(kf.cos_yaw, kf.sin_yaw).transpose() * skewMatrix(y);
        for (int i = 0; i < kCorners; ++i) {
          const int f = forceIndex(k, foot, i);
          for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 3; ++a) emit(stepIndex(slot) + b, f + a, block(b, a));
        }
      }
    }
  }
}

void CentroidalMpcProblem::jacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const {
  int e = 0;
  visitJacobian(zero_x_, [&](int r, int c, double) {
    rows(e) = r;
    cols(e) = c;
    ++e;
  });
}

void CentroidalMpcProblem::hessianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const {
  int e = 0;
  for (; e < cost_hessian_.nonzeros(); ++e) {
    rows(e) = cost_hessian_.rows()[static_cast<std::size_t>(e)];
    cols(e) = cost_hessian_.cols()[static_cast<std::size_t>(e)];
  }
  visitConstraintHessian(zero_y_, [&](int r, int c, double) {
    rows(e) = r;
    cols(e) = c;
    ++e;
  });
}

void CentroidalMpcProblem::residualJacobianStructure(Eigen::Ref<Eigen::VectorXi> rows,
                                                     Eigen::Ref<Eigen::VectorXi> cols) const {
  int e = 0;
  visitResiduals(zero_x_, [&](int r, double, int j1, double, int j2, double) {
    rows(e) = r;
    cols(e++) = j1;
    if (j2 >= 0) {
      rows(e) = r;
      cols(e++) = j2;
    }
  });
}

bool CentroidalMpcProblem::cost(const Eigen::VectorXd& x, double& f) {
  f = 0.0;
  visitResiduals(x, [&](int, double r, int, double, int, double) { f += 0.5 * r * r; });
  return std::isfinite(f);
}

bool CentroidalMpcProblem::costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> gradient) {
  gradient.setZero();
  visitResiduals(x, [&](int, double r, int j1, double v1, int j2, double v2) {
    gradient(j1) += r * v1;
    if (j2 >= 0) gradient(j2) += r * v2;
  });
  return gradient.allFinite();
}

bool CentroidalMpcProblem::constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) {
  const double dt = options_.knot_interval_s, m = model_.mass_kg, mu = model_.friction;
  g.head<9>() = x.head<9>();
  for (int k = 0; k < N_; ++k) {
    const int r = dynamicsRow(k), s = stateIndex(k), next = stateIndex(k + 1);
    const Eigen::Vector3d c = x.segment<3>(s);
    Eigen::Vector3d total = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    for (int foot = 0; foot < 2; ++foot)
      for (int i = 0; i < kCorners; ++i) {
        const Eigen::Vector3d f = x.segment<3>(forceIndex(k, foot, i));
        total += f;
        torque += (cornerPosition(x, k, foot, i) - c).cross(f);
      }
    g.segment<3>(r) = x.segment<3>(next) - c - dt * x.segment<3>(s + 3) - (0.5 * dt * dt / m) * total;
    g.segment<3>(r + 3) = x.segment<3>(next + 3) - x.segment<3>(s + 3) - (dt / m) * total;
    g.segment<3>(r + 6) = x.segment<3>(next + 6) - x.segment<3>(s + 6) - dt * torque;
    for (int foot = 0; foot < 2; ++foot) {
      const KnotFoot& kf = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)];
      for (int i = 0; i < kCorners; ++i) {
        const Eigen::Vector3d f = x.segment<3>(forceIndex(k, foot, i));
        const double t1 = kf.cos_yaw * f.x() + kf.sin_yaw * f.y(), t2 = -kf.sin_yaw * f.x() + kf.cos_yaw * f.y();
        const int row = frictionRow(k, foot, i);
        g(row) = mu * f.z() - t1;
        g(row + 1) = mu * f.z() + t1;
        g(row + 2) = mu * f.z() - t2;
        g(row + 3) = mu * f.z() + t2;
      }
    }
  }
  return g.allFinite();
}

bool CentroidalMpcProblem::jacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) {
  int e = 0;
  visitJacobian(x, [&](int, int, double v) { values(e++) = v; });
  return values.allFinite();
}

bool CentroidalMpcProblem::hessianValues(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& y_g,
                                         Eigen::Ref<Eigen::VectorXd> values) {
  (void)x;  // the cost is quadratic and the constraint curvature bilinear: the Hessian does not depend on x
  const int cost_nonzeros = cost_hessian_.nonzeros();
  cost_hessian_.values(residual_jacobian_values_, sigma, values.head(cost_nonzeros));
  int e = cost_nonzeros;
  visitConstraintHessian(y_g, [&](int, int, double v) { values(e++) = v; });
  return values.allFinite();
}

bool CentroidalMpcProblem::residuals(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> r) {
  visitResiduals(x, [&](int i, double v, int, double, int, double) { r(i) = v; });
  return r.allFinite();
}

bool CentroidalMpcProblem::residualJacobianValues(const Eigen::VectorXd&, Eigen::Ref<Eigen::VectorXd> values) {
  values = residual_jacobian_values_;
  return true;
}

// --- warm start and outputs ---

void CentroidalMpcProblem::initialGuess(Eigen::VectorXd& x) const {
  x.setZero(n_);
  x.segment<3>(0) = input_.com_W;
  x.segment<3>(3) = input_.com_velocity_W;
  x.segment<3>(6) = input_.angular_momentum_W;
  for (int k = 1; k <= N_; ++k) {
    x.segment<3>(stateIndex(k)) = input_.com_reference_W[static_cast<std::size_t>(k)];
    x.segment<3>(stateIndex(k) + 3) = input_.com_velocity_reference_W[static_cast<std::size_t>(k)];
  }
  for (int k = 0; k < N_; ++k)
    for (int foot = 0; foot < 2; ++foot)
      for (int i = 0; i < kCorners; ++i)
        x(forceIndex(k, foot, i) + 2) = knot_feet_[static_cast<std::size_t>(k)][static_cast<std::size_t>(foot)].nominal_fz;
}

void CentroidalMpcProblem::shiftOneKnot(Eigen::VectorXd& x, int landed_slots) const {
  const int knots_end = kKnotStride * N_ + kStateSize;
  // [s_0 f_0 ... s_N]: one stride forward; s_N stays, and f_N-1 stays (repeated).
  for (int j = 0; j + kKnotStride < knots_end; ++j) x(j) = x(j + kKnotStride);
  landed_slots = std::clamp(landed_slots, 0, S_);
  for (int s = 0; s < S_; ++s) {
    const int from = s + landed_slots;
    x.segment<2>(stepIndex(s)) = from < S_ ? Eigen::Vector2d(x.segment<2>(stepIndex(from))) : Eigen::Vector2d::Zero();
  }
}

void CentroidalMpcProblem::shiftConstraintMultipliers(Eigen::VectorXd& y_g) const {
  // Every knot block moves one forward, the last repeated. The initial-state rows take knot 1's
  // dynamics multipliers (the new knot 0's): at a solution y_init = -(grad_s0 f + J_dyn0' y_dyn0),
  // about y_dyn0 since the dynamics rows depend on s_0 through -I plus dT terms.
  const int from = N_ > 1 ? dynamicsRow(1) : dynamicsRow(0);
  for (int i = 0; i < kStateSize; ++i) y_g(i) = y_g(from + i);
  for (int i = kStateSize; i + kRowsPerKnot < m_; ++i) y_g(i) = y_g(i + kRowsPerKnot);
}

void CentroidalMpcProblem::stateAt(const Eigen::VectorXd& x, double t_s, Eigen::Vector3d& com_W,
                                   Eigen::Vector3d& com_velocity_W, Eigen::Vector3d& angular_momentum_W) const {
  const double dt = options_.knot_interval_s;
  const double t = std::clamp(t_s, 0.0, dt * N_);
  const int k = std::min(static_cast<int>(t / dt), N_ - 1);
  const double tau = t - k * dt;
  const int s = stateIndex(k);
  Eigen::Vector3d total = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (int foot = 0; foot < 2; ++foot)
    for (int i = 0; i < kCorners; ++i) {
      const Eigen::Vector3d f = x.segment<3>(forceIndex(k, foot, i));
      total += f;
      torque += (cornerPosition(x, k, foot, i) - x.segment<3>(s)).cross(f);
    }
  const Eigen::Vector3d a = total / model_.mass_kg + Eigen::Vector3d(0.0, 0.0, -model_.gravity_m_s2);
  com_W = x.segment<3>(s) + tau * x.segment<3>(s + 3) + 0.5 * tau * tau * a;
  com_velocity_W = x.segment<3>(s + 3) + tau * a;
  angular_momentum_W = x.segment<3>(s + 6) + tau * torque;
}

void CentroidalMpcProblem::extractSolution(const Eigen::VectorXd& x, CentroidalMpcSolution& out) const {
  const auto knots = static_cast<std::size_t>(N_) + 1;
  out.com_W.resize(knots);
  out.com_velocity_W.resize(knots);
  out.angular_momentum_W.resize(knots);
  for (int k = 0; k <= N_; ++k) {
    out.com_W[static_cast<std::size_t>(k)] = x.segment<3>(stateIndex(k));
    out.com_velocity_W[static_cast<std::size_t>(k)] = x.segment<3>(stateIndex(k) + 3);
    out.angular_momentum_W[static_cast<std::size_t>(k)] = x.segment<3>(stateIndex(k) + 6);
  }
  out.step_adjustment.resize(static_cast<std::size_t>(S_));
  for (int s = 0; s < S_; ++s) out.step_adjustment[static_cast<std::size_t>(s)] = x.segment<2>(stepIndex(s));
  out.footstep_position_W.resize(input_.footsteps.size());
  for (std::size_t j = 0; j < input_.footsteps.size(); ++j) out.footstep_position_W[j] = input_.footsteps[j].position_W;
  for (int s = 0; s < S_; ++s) {
    const int j = slot_footstep_[static_cast<std::size_t>(s)];
    if (j < 0) continue;
    const double yaw = input_.footsteps[static_cast<std::size_t>(j)].yaw_rad;
    out.footstep_position_W[static_cast<std::size_t>(j)] +=
        planarRotation(std::cos(yaw), std::sin(yaw)) * x.segment<2>(stepIndex(s));
  }
  for (int foot = 0; foot < 2; ++foot) {
    const KnotFoot& kf = knot_feet_[0][static_cast<std::size_t>(foot)];
    out.foot_in_contact[static_cast<std::size_t>(foot)] = kf.footstep >= 0;
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    if (kf.footstep >= 0) {
      const Eigen::Vector3d origin = out.footstep_position_W[static_cast<std::size_t>(kf.footstep)];
      for (int i = 0; i < kCorners; ++i) {
        const Eigen::Vector3d f = x.segment<3>(forceIndex(0, foot, i));
        force += f;
        torque += (cornerPosition(x, 0, foot, i) - origin).cross(f);
      }
    }
    out.foot_force_W[static_cast<std::size_t>(foot)] = force;
    out.foot_torque_W[static_cast<std::size_t>(foot)] = torque;
  }
}

// --- the record family ---

namespace {
constexpr double kParametersVersion = 1.0;

class ParameterReader {
 public:
  explicit ParameterReader(const std::vector<double>& v) : v_(v) {}
  double next(const char* what) {
    if (i_ >= v_.size())
      throw std::invalid_argument(fmt::format("centroidal_mpc parameters: ended before {} (entry {})", what, i_));
    const double d = v_[i_++];
    if (!std::isfinite(d)) throw std::invalid_argument(fmt::format("centroidal_mpc parameters: {} is not finite", what));
    return d;
  }
  int integer(const char* what, int lo, int hi) {
    const double d = next(what);
    if (d < lo || d > hi || std::floor(d) != d)
      throw std::invalid_argument(fmt::format("centroidal_mpc parameters: {}: expected an integer in [{}, {}], got {}",
                                              what, lo, hi, d));
    return static_cast<int>(d);
  }
  Eigen::Vector3d vector3(const char* what) {
    Eigen::Vector3d r;
    for (int a = 0; a < 3; ++a) r(a) = next(what);
    return r;
  }
  bool done() const { return i_ == v_.size(); }

 private:
  const std::vector<double>& v_;
  std::size_t i_ = 0;
};
}  // namespace

// [version, N, S, dT, com_weight 3, com_velocity_weight 3, w_L, w_f, w_df, w_step, min_fz, box_x, box_y,
//  mass, friction, gravity, corners 2 x 4 x 2, com 3, com velocity 3, L 3, references (N+1) x 6,
//  footstep count F, F x (foot, x, y, z, yaw, adjustable), contact N x 2].
std::vector<double> CentroidalMpcProblem::toParameters() const {
  const CentroidalMpcOptions& o = options_;
  std::vector<double> v = {kParametersVersion, static_cast<double>(N_), static_cast<double>(S_), o.knot_interval_s};
  for (int a = 0; a < 3; ++a) v.push_back(o.com_weight(a));
  for (int a = 0; a < 3; ++a) v.push_back(o.com_velocity_weight(a));
  v.insert(v.end(), {o.angular_momentum_weight, o.force_weight, o.force_rate_weight, o.step_adjustment_weight,
                     o.min_normal_force_n, o.step_box_half_length_m, o.step_box_half_width_m, model_.mass_kg,
                     model_.friction, model_.gravity_m_s2});
  for (const auto& foot : model_.corners_S)
    for (const Eigen::Vector2d& c : foot) v.insert(v.end(), {c.x(), c.y()});
  const auto push3 = [&](const Eigen::Vector3d& p) { v.insert(v.end(), {p.x(), p.y(), p.z()}); };
  push3(input_.com_W);
  push3(input_.com_velocity_W);
  push3(input_.angular_momentum_W);
  for (std::size_t k = 0; k <= static_cast<std::size_t>(N_); ++k) {
    push3(input_.com_reference_W[k]);
    push3(input_.com_velocity_reference_W[k]);
  }
  v.push_back(static_cast<double>(input_.footsteps.size()));
  for (const CentroidalFootstep& f : input_.footsteps) {
    v.push_back(static_cast<double>(f.foot));
    push3(f.position_W);
    v.insert(v.end(), {f.yaw_rad, f.adjustable ? 1.0 : 0.0});
  }
  for (const auto& c : input_.contact) v.insert(v.end(), {static_cast<double>(c[0]), static_cast<double>(c[1])});
  return v;
}

std::unique_ptr<CentroidalMpcProblem> CentroidalMpcProblem::fromParameters(const std::vector<double>& parameters) {
  ParameterReader r(parameters);
  if (r.integer("version", 1, 1) != 1) throw std::invalid_argument("centroidal_mpc parameters: unknown version");
  CentroidalMpcOptions o;
  o.horizon_knots = r.integer("N", 1, 200);
  o.adjustable_footsteps = r.integer("S", 0, 2);
  o.knot_interval_s = r.next("knot_interval_s");
  o.com_weight = r.vector3("com_weight");
  o.com_velocity_weight = r.vector3("com_velocity_weight");
  o.angular_momentum_weight = r.next("angular_momentum_weight");
  o.force_weight = r.next("force_weight");
  o.force_rate_weight = r.next("force_rate_weight");
  o.step_adjustment_weight = r.next("step_adjustment_weight");
  o.min_normal_force_n = r.next("min_normal_force_n");
  o.step_box_half_length_m = r.next("step_box_half_length_m");
  o.step_box_half_width_m = r.next("step_box_half_width_m");
  CentroidalModel model;
  model.mass_kg = r.next("mass_kg");
  model.friction = r.next("friction");
  model.gravity_m_s2 = r.next("gravity_m_s2");
  for (auto& foot : model.corners_S)
    for (Eigen::Vector2d& c : foot) {
      c.x() = r.next("corner x");
      c.y() = r.next("corner y");
    }
  if (const std::string e = o.validate(); !e.empty()) throw std::invalid_argument("centroidal_mpc parameters: " + e);
  if (const std::string e = model.validate(); !e.empty()) throw std::invalid_argument("centroidal_mpc parameters: " + e);
  CentroidalMpcInput in;
  in.resize(o.horizon_knots);
  in.com_W = r.vector3("com");
  in.com_velocity_W = r.vector3("com velocity");
  in.angular_momentum_W = r.vector3("angular momentum");
  for (int k = 0; k <= o.horizon_knots; ++k) {
    in.com_reference_W[static_cast<std::size_t>(k)] = r.vector3("com reference");
    in.com_velocity_reference_W[static_cast<std::size_t>(k)] = r.vector3("com velocity reference");
  }
  in.footsteps.resize(static_cast<std::size_t>(r.integer("footstep count", 0, kMaxFootsteps)));
  for (CentroidalFootstep& f : in.footsteps) {
    f.foot = static_cast<Foot>(r.integer("footstep foot", 0, 1));
    f.position_W = r.vector3("footstep position");
    f.yaw_rad = r.next("footstep yaw");
    f.adjustable = r.integer("footstep adjustable", 0, 1) == 1;
  }
  for (auto& c : in.contact) {
    c[0] = r.integer("contact left", -1, kMaxFootsteps);
    c[1] = r.integer("contact right", -1, kMaxFootsteps);
  }
  if (!r.done()) throw std::invalid_argument("centroidal_mpc parameters: numbers left after the contact schedule");
  auto problem = std::make_unique<CentroidalMpcProblem>(o, model);
  if (const std::string e = problem->setInput(in); !e.empty()) throw std::invalid_argument("centroidal_mpc parameters: " + e);
  return problem;
}

void registerCentroidalMpcFamily() {
  nlp::registerProblemFamily("centroidal_mpc", [](const std::vector<double>& parameters) -> std::unique_ptr<nlp::NlpProblem> {
    return CentroidalMpcProblem::fromParameters(parameters);
  });
}

}  // namespace telewalk::control
