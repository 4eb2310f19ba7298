#include "control/dcm_mpc.hpp"

#include "io/config.hpp"
#include "solvers/registry.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace telewalk::control {

namespace {
constexpr int kRowsPerSample = trajectory::SupportPolygon::kMaxVertices;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kProjectionTolerance_m = 1e-9;  // QP constraint residuals stay far below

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
  t.rejectUnknownKeys({"sampling_s", "horizon_samples", "dcm_weight", "terminal_dcm_weight", "zmp_weight",
                       "zmp_increment_weight", "solver", "solver_settings"});
  Options o;
  o.sampling_s = t.getDouble("sampling_s", o.sampling_s, io::Range{0.0, 0.5, true, false});
  o.horizon_samples = static_cast<int>(t.getInt("horizon_samples", o.horizon_samples, io::Range::between(1, 400)));
  o.dcm_weight = t.getDouble("dcm_weight", o.dcm_weight, io::Range::positive());
  o.terminal_dcm_weight = t.getDouble("terminal_dcm_weight", o.terminal_dcm_weight, io::Range::nonNegative());
  o.zmp_weight = t.getDouble("zmp_weight", o.zmp_weight, io::Range::nonNegative());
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
      fallback_(fallback, control_period_s),
      fallback_period_s_(control_period_s),
      fallback_gain_(fallback.kp) {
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
  // Per axis: H = Phi' Q Phi + W I + R D'D, D the first-difference matrix (D u)_k = u_k - u_{k-1}.
  Eigen::MatrixXd D = Eigen::MatrixXd::Identity(N, N);
  for (int k = 1; k < N; ++k) D(k, k - 1) = -1.0;
  const Eigen::MatrixXd Haxis = PhiTQ_ * Phi_ + options.zmp_weight * Eigen::MatrixXd::Identity(N, N) +
                                options.zmp_increment_weight * D.transpose() * D;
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
  loop_keys_.assign(N, std::numeric_limits<std::uint64_t>::max());
  loop_polygons_.assign(N, trajectory::SupportPolygon{});
  sample_.ref_x.setZero(N);
  sample_.ref_y.setZero(N);
  sample_.zmp_ref_x.setZero(N);
  sample_.zmp_ref_y.setZero(N);
  sample_.polygons.assign(N, trajectory::SupportPolygon{});
  sample_.keys.assign(N, 0);
  solution_.u.setZero(2 * N);
  solver_->reserve(2 * N, kRowsPerSample * N);
  // One solve at construction (g = 0, rows unbounded): QpSolver::solve() sizes its result vectors
  // on the first solve at a size, which reserve() does not do; afterwards update() allocates nothing.
  (void)solver_->solve(problem_);
  solver_->resetWarmStart();
}

void DcmMpc::reset(const Eigen::Vector2d& zmp_W) {
  u_prev_ = zmp_W;
  // The QP and its rows belong to the worker once it runs (the plan's new revision after a reset
  // makes it rebuild every row anyway).
  if (!on_worker_) {
    solver_->resetWarmStart();
    std::fill(row_key_.begin(), row_key_.end(), std::numeric_limits<std::uint64_t>::max());
  }
  std::fill(loop_keys_.begin(), loop_keys_.end(), std::numeric_limits<std::uint64_t>::max());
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

double DcmMpc::supportTime(const trajectory::WalkingTrajectory& plan, double t0) const {
  // The contacts at the sample's end (just before it: the next sample owns t0 + dT). Contact sets
  // only shrink to one foot or grow back to two, so the end with fewer feet bounds the whole sample.
  const double t1 = t0 + options_.sampling_s * (1.0 - 1e-6);
  const trajectory::ContactState c0 = plan.contactAt(t0), c1 = plan.contactAt(t1);
  const int n0 = int(c0.left_in_contact) + int(c0.right_in_contact);
  const int n1 = int(c1.left_in_contact) + int(c1.right_in_contact);
  return n1 < n0 ? t1 : t0;
}

void DcmMpc::takeSample(const DcmControlInput& in, MpcSample& sample) {
  const trajectory::WalkingTrajectory& plan = *in.plan;
  const double dT = options_.sampling_s;
  Eigen::Vector2d ref_prev = plan.dcmAt(in.t_s).dcm;
  // Each sample's polygon, recomputed only when the contact phase (or plan) it comes from changes.
  for (int k = 0; k < N_; ++k) {
    const double t = supportTime(plan, in.t_s + k * dT);
    const std::uint64_t key = (plan.revisionAt(t) << 16) ^ static_cast<std::uint64_t>(plan.contactAt(t).phase);
    if (key != loop_keys_[k]) {
      plan.supportPolygonAt(t, plan.options().feet.zmp_box, loop_polygons_[k]);
      loop_keys_[k] = key;
    }
    // A sample slot keeps its polygons between uses (the loop's own sample, or a triple-buffer slot):
    // copied only when the slot's key for k is not the current one.
    if (sample.keys[k] != loop_keys_[k]) {
      sample.polygons[k] = loop_polygons_[k];
      sample.keys[k] = loop_keys_[k];
    }
    const Eigen::Vector2d ref = plan.dcmAt(in.t_s + (k + 1) * dT).dcm;
    sample.ref_x[k] = ref.x();
    sample.ref_y[k] = ref.y();
    const Eigen::Vector2d zmp_ref = (ref - a_ * ref_prev) / b_;
    sample.zmp_ref_x[k] = zmp_ref.x();
    sample.zmp_ref_y[k] = zmp_ref.y();
    ref_prev = ref;
  }
  sample.sequence = ++sequence_;
  sample.t_s = in.t_s;
  sample.dcm_W = in.dcm_W;
  sample.u_prev_W = u_prev_;
}

void DcmMpc::solveSample(const MpcSample& sample, MpcSolution& solution) {
  const int N = N_;
  const std::int64_t rebuilds_before = row_rebuilds_;
  for (int k = 0; k < N; ++k)
    if (sample.keys[k] != row_key_[k]) {
      writeRows(k, sample.polygons[k]);
      row_key_[k] = sample.keys[k];
    }
  // Gradient: per axis Phi' Q (a^k xi_0 - xi_ref) - W u_ref - R u_prev e_0.
  for (int k = 0; k < N; ++k) {
    tmp_x_[k] = a_pow_[k] * sample.dcm_W.x() - sample.ref_x[k];
    tmp_y_[k] = a_pow_[k] * sample.dcm_W.y() - sample.ref_y[k];
  }
  r_x_.noalias() = PhiTQ_ * tmp_x_;
  r_y_.noalias() = PhiTQ_ * tmp_y_;
  for (int k = 0; k < N; ++k) {
    problem_.g[2 * k] = r_x_[k] - options_.zmp_weight * sample.zmp_ref_x[k];
    problem_.g[2 * k + 1] = r_y_[k] - options_.zmp_weight * sample.zmp_ref_y[k];
  }
  problem_.g[0] -= options_.zmp_increment_weight * sample.u_prev_W.x();
  problem_.g[1] -= options_.zmp_increment_weight * sample.u_prev_W.y();

  // H is fixed after construction and A changes only with a rebuilt row: say so, so the solver
  // neither compares nor copies them. After a rebuild (the rows of one or a few samples) the solver
  // compares, so that it keeps the working-set rows that did not change ("Changed" would drop them all).
  const qp::QpDataChange change{qp::DataChange::Unchanged,
                                row_rebuilds_ == rebuilds_before ? qp::DataChange::Unchanged : qp::DataChange::Unknown};
  const qp::QpResult& res = solver_->solve(problem_, change);
  last_dcm_ = sample.dcm_W;
  solution.sequence = sample.sequence;
  solution.t_s = sample.t_s;
  solution.dcm_W = sample.dcm_W;
  solution.ok = res.isSolutionUsable();
  if (solution.ok) solution.u = res.x;
  solution.iterations = res.iterations;
  solution.solve_time_s = res.solve_time_s;
}

void DcmMpc::applySolution(const DcmControlInput& in, const MpcSolution* solution) {
  // The sample of the horizon that contains t (0 in the loop; on the worker the solution is usually
  // one control period old, inside its first 0.04 s sample).
  int k = -1;
  double age = 0;
  if (solution && solution->ok) {
    age = in.t_s - solution->t_s;
    k = static_cast<int>(std::floor(age / options_.sampling_s + 1e-9));
    if (age < -1e-9 || k >= N_) k = -1;
  }
  if (k >= 0) {
    Eigen::Vector2d u = solution->u.segment<2>(2 * k);
    bool projected = false;
    if (age > 1e-9) {
      // An older solution planned for the DCM it was given: the DCM it predicts now, and the
      // instantaneous law's gain on the difference to the measured one, so the ZMP still reacts to
      // what happened since (a push, a late worker). Zero when the robot did what the MPC predicted.
      Eigen::Vector2d xi = solution->dcm_W;
      for (int j = 0; j < k; ++j) xi = a_ * xi + b_ * solution->u.segment<2>(2 * j);
      const double e = std::exp(omega_ * (age - k * options_.sampling_s));
      xi = e * xi + (1.0 - e) * u;
      u += fallback_gain_.cwiseProduct(in.dcm_W - xi);
    } else if (options_.zmp_weight > 0.0) {
      // u_0 is held for one control period, not for the sample's dT: its feed-forward part u_ref,0 (the
      // plan's mean ZMP over dT, ahead of the plan by ~v dT / 2) becomes the plan's ZMP now, and the
      // feedback part u_0 - u_ref,0 stays. Without this the LIPM walk tracked with a 6 mm offset.
      const Eigen::Vector2d zmp_ref0(sample_.zmp_ref_x[0], sample_.zmp_ref_y[0]);
      u += in.plan->dcmAt(in.t_s).zmp - zmp_ref0;
    }
    // The QP kept u_k in its sample's polygon, which is inside the polygon at t unless the plan
    // changed since (the worker) or the correction above pushed it out: then it is projected.
    output_.zmp_demanded_W = u;
    const trajectory::WalkingTrajectory& plan = *in.plan;
    plan.supportPolygonAt(in.t_s, plan.options().feet.zmp_box, polygon_);
    if (!polygon_.contains(u, kProjectionTolerance_m)) {
      u = polygon_.project(u);
      projected = true;
    }
    output_.zmp_W = u;
    output_.saturated = projected;
    output_.solver_ok = true;
  } else {
    const trajectory::WalkingTrajectory& plan = *in.plan;
    plan.supportPolygonAt(in.t_s, plan.options().feet.zmp_box, polygon_);
    const DcmControlOutput& f = fallback_.compute(plan.dcmAt(in.t_s), in.dcm_W, omega_, &polygon_);
    output_.zmp_W = f.zmp_W;
    output_.zmp_demanded_W = f.zmp_demanded_W;
    output_.saturated = f.saturated;
    output_.solver_ok = false;
  }
  if (solution) {
    output_.iterations = solution->iterations;
    output_.solve_time_s = solution->solve_time_s;
  }
  u_prev_ = output_.zmp_W;
}

const DcmControlOutput& DcmMpc::update(const DcmControlInput& in) {
  if (!on_worker_) {
    takeSample(in, sample_);
    solveSample(sample_, solution_);
    applySolution(in, &solution_);
    return output_;
  }
  takeSample(in, samples_->back());
  samples_->publish();
  ++worker_stats_.samples_posted;
  if (doorbell_) {
    doorbell_->fetch_add(1, std::memory_order_release);
    doorbell_->notify_one();
  }
  solutions_->take();
  const MpcSolution* solution = solutions_->hasFront() ? &solutions_->front() : nullptr;
  applySolution(in, solution);
  if (output_.solver_ok) {
    ++worker_stats_.solutions_used;
    const long age = std::lround((in.t_s - solution->t_s) / fallback_period_s_);
    worker_stats_.max_age_cycles = std::max(worker_stats_.max_age_cycles, age);
  } else {
    ++worker_stats_.fallback_cycles;
  }
  return output_;
}

void DcmMpc::runOnWorker(std::atomic<std::uint32_t>* doorbell) {
  const int N = N_;
  const auto size_sample = [N](MpcSample& s) {
    s.ref_x.setZero(N);
    s.ref_y.setZero(N);
    s.zmp_ref_x.setZero(N);
    s.zmp_ref_y.setZero(N);
    s.polygons.assign(N, trajectory::SupportPolygon{});
    s.keys.assign(N, 0);
  };
  const auto size_solution = [N](MpcSolution& s) { s.u.setZero(2 * N); };
  samples_ = std::make_unique<io::TripleBuffer<MpcSample>>(size_sample);
  solutions_ = std::make_unique<io::TripleBuffer<MpcSolution>>(size_solution);
  doorbell_ = doorbell;
  on_worker_ = true;
  worker_stats_ = {};
  solver_->resetWarmStart();
}

bool DcmMpc::serveWorker() {
  if (!on_worker_ || !samples_->take()) return false;
  solveSample(samples_->front(), solutions_->back());
  solutions_->publish();
  return true;
}

Eigen::Vector2d DcmMpc::predictedDcm(int k) const {
  const Eigen::VectorXd& x = solver_->result().x;
  Eigen::Vector2d xi = last_dcm_;
  for (int j = 0; j < k && 2 * j + 1 < x.size(); ++j) xi = a_ * xi + b_ * x.segment<2>(2 * j);
  return xi;
}

}  // namespace telewalk::control
