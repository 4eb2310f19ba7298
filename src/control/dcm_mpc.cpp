#include "control/dcm_mpc.hpp"

#include "io/config.hpp"
#include "solvers/registry.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace telewalk::control {

namespace {
constexpr int kRowsPerSample = trajectory::SupportPolygon::kMaxVertices;
constexpr double kInf = std::numeric_limits<double>::infinity();

qp::SolverSettings readSettings(const io::ConfigTable& t) {
  qp::SolverSettings s;
  for (auto&& [k, node] : t.raw()) {
    const std::string key(k.str());
    if (auto d = node.value_exact<double>())
      s[key] = *d;
    else if (auto i = node.value_exact<int64_t>())
      s[key] = *i;
    else if (auto b = node.value_exact<bool>())
      s[key] = *b;
    else if (auto str = node.value_exact<std::string>())
      s[key] = *str;
    else
      t.fail(key, "expected a number, a boolean or a string");
  }
  return s;
}
}  // namespace

DcmMpc::Options DcmMpc::Options::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"sampling_s", "horizon_samples", "dcm_weight", "terminal_dcm_weight", "zmp_increment_weight",
                       "solver", "solver_settings"});
  Options o;
  o.sampling_s = t.getDouble("sampling_s", o.sampling_s, io::Range{0.0, 0.5, true, false});
  o.horizon_samples = static_cast<int>(t.getInt("horizon_samples", o.horizon_samples, io::Range::between(1, 400)));
  o.dcm_weight = t.getDouble("dcm_weight", o.dcm_weight, io::Range::positive());
  o.terminal_dcm_weight = t.getDouble("terminal_dcm_weight", o.terminal_dcm_weight, io::Range::nonNegative());
  o.zmp_increment_weight = t.getDouble("zmp_increment_weight", o.zmp_increment_weight, io::Range::positive());
  if (t.has("solver")) o.solver = t.getString("solver");
  if (auto s = t.optionalTable("solver_settings")) o.solver_settings = readSettings(*s);
  try {
    (void)qp::makeSolver(o.solver, o.solver_settings);  // validates the name and the settings
  } catch (const std::invalid_argument& e) {
    t.fail(t.has("solver_settings") ? "solver_settings" : "solver", e.what());
  }
  return o;
}

DcmMpc::DcmMpc(const Options& options, double omega, const DcmController::Options& fallback, double control_period_s)
    : options_(options),
      omega_(omega),
      N_(options.horizon_samples),
      a_(std::exp(omega * options.sampling_s)),
      b_(1.0 - a_),
      solver_(qp::makeSolver(options.solver, options.solver_settings)),
      fallback_(fallback, control_period_s) {
  const int N = N_;
  Phi_.setZero(N, N);
  a_pow_.resize(N);
  q_.setConstant(N, options.dcm_weight);
  q_[N - 1] += options.terminal_dcm_weight;
  for (int k = 0; k < N; ++k) {
    a_pow_[k] = std::pow(a_, k + 1);
    for (int j = 0; j <= k; ++j) Phi_(k, j) = std::pow(a_, k - j) * b_;
  }
  PhiTQ_ = Phi_.transpose() * q_.asDiagonal();
  // Per axis: H = Phi' Q Phi + R D'D, D the first-difference matrix (D u)_k = u_k - u_{k-1}.
  Eigen::MatrixXd D = Eigen::MatrixXd::Identity(N, N);
  for (int k = 1; k < N; ++k) D(k, k - 1) = -1.0;
  const Eigen::MatrixXd Haxis = PhiTQ_ * Phi_ + options.zmp_increment_weight * D.transpose() * D;
  problem_.resize(2 * N, kRowsPerSample * N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      problem_.H(2 * i, 2 * j) = Haxis(i, j);
      problem_.H(2 * i + 1, 2 * j + 1) = Haxis(i, j);
    }
  r_x_.setZero(N);
  r_y_.setZero(N);
  tmp_x_.setZero(N);
  tmp_y_.setZero(N);
  row_key_.assign(N, std::numeric_limits<std::uint64_t>::max());
  solver_->reserve(2 * N, kRowsPerSample * N);
  // One solve at construction (g = 0, rows unbounded): QpSolver::solve() sizes its result vectors
  // on the first solve at a size, which reserve() does not do; afterwards update() allocates nothing.
  (void)solver_->solve(problem_);
  solver_->resetWarmStart();
}

void DcmMpc::reset(const Eigen::Vector2d& zmp_W) {
  u_prev_ = zmp_W;
  solver_->resetWarmStart();
  std::fill(row_key_.begin(), row_key_.end(), std::numeric_limits<std::uint64_t>::max());
  fallback_.reset(zmp_W);
  output_ = {};
  output_.zmp_W = output_.zmp_demanded_W = zmp_W;
}

void DcmMpc::writeRows(int k, const trajectory::SupportPolygon& poly) {
  for (int r = 0; r < kRowsPerSample; ++r) {
    const int row = kRowsPerSample * k + r;
    const int e = r < poly.size() ? r : 0;
    problem_.A(row, 2 * k) = poly.normal(e).x();
    problem_.A(row, 2 * k + 1) = poly.normal(e).y();
    problem_.lbA[row] = -kInf;
    problem_.ubA[row] = r < poly.size() ? poly.offset(e) : kInf;
  }
  ++row_rebuilds_;
}

const DcmControlOutput& DcmMpc::update(const DcmControlInput& in) {
  const trajectory::WalkingTrajectory& plan = *in.plan;
  const double dT = options_.sampling_s;
  const int N = N_;
  // Constraint rows of every sample, rebuilt only when its contact phase changes.
  const std::int64_t rebuilds_before = row_rebuilds_;
  for (int k = 0; k < N; ++k) {
    const double t = in.t_s + k * dT;
    const std::uint64_t key = (plan.revisionAt(t) << 16) ^ static_cast<std::uint64_t>(plan.contactAt(t).phase);
    if (key != row_key_[k]) {
      plan.supportPolygonAt(t, plan.options().feet.zmp_box, polygon_);
      writeRows(k, polygon_);
      row_key_[k] = key;
    }
  }
  // Gradient: per axis Phi' Q (a^k xi_0 - xi_ref) - R u_prev e_0.
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector2d ref = plan.dcmAt(in.t_s + (k + 1) * dT).dcm;
    tmp_x_[k] = a_pow_[k] * in.dcm_W.x() - ref.x();
    tmp_y_[k] = a_pow_[k] * in.dcm_W.y() - ref.y();
  }
  r_x_.noalias() = PhiTQ_ * tmp_x_;
  r_y_.noalias() = PhiTQ_ * tmp_y_;
  for (int k = 0; k < N; ++k) {
    problem_.g[2 * k] = r_x_[k];
    problem_.g[2 * k + 1] = r_y_[k];
  }
  problem_.g[0] -= options_.zmp_increment_weight * u_prev_.x();
  problem_.g[1] -= options_.zmp_increment_weight * u_prev_.y();

  // H is fixed after construction and A changes only with a rebuilt row: say so, so the solver
  // neither compares nor copies them. After a rebuild (the rows of one or a few samples) the solver
  // compares, so that it keeps the working-set rows that did not change ("Changed" would drop them all).
  const qp::QpDataChange change{qp::DataChange::Unchanged,
                                row_rebuilds_ == rebuilds_before ? qp::DataChange::Unchanged : qp::DataChange::Unknown};
  const qp::QpResult& res = solver_->solve(problem_, change);
  last_dcm_ = in.dcm_W;
  if (res.isSolutionUsable()) {
    output_.zmp_W = res.x.head<2>();
    output_.zmp_demanded_W = output_.zmp_W;
    output_.saturated = false;
    output_.solver_ok = true;
  } else {
    plan.supportPolygonAt(in.t_s, plan.options().feet.zmp_box, polygon_);
    const DcmControlOutput& f = fallback_.compute(plan.dcmAt(in.t_s), in.dcm_W, omega_, &polygon_);
    output_.zmp_W = f.zmp_W;
    output_.zmp_demanded_W = f.zmp_demanded_W;
    output_.saturated = f.saturated;
    output_.solver_ok = false;
  }
  output_.iterations = res.iterations;
  output_.solve_time_s = res.solve_time_s;
  u_prev_ = output_.zmp_W;
  return output_;
}

Eigen::Vector2d DcmMpc::predictedDcm(int k) const {
  const Eigen::VectorXd& x = solver_->result().x;
  Eigen::Vector2d xi = last_dcm_;
  for (int j = 0; j < k && 2 * j + 1 < x.size(); ++j) xi = a_ * xi + b_ * x.segment<2>(2 * j);
  return xi;
}

}  // namespace telewalk::control
