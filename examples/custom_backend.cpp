// Example 3: a QP backend written outside telewalk, registered at start-up with qp::registerSolver
// and then found by name everywhere a backend is chosen (makeSolver, a [solver] TOML table, --solver
// in a program that registers it). This one solves equality-constrained QPs by one KKT factorisation
// and says so when a problem has inequalities; telewalk checks its answers with its own residuals.
#include <Eigen/Dense>
#include <cstdio>
#include <telewalk/control/solver_config.hpp>
#include <telewalk/io/config.hpp>
#include <telewalk/solvers/registry.hpp>

namespace qp = telewalk::qp;

class KktEqualitySolver final : public qp::QpSolver {
 public:
  std::string_view name() const override { return "kkt-equality"; }
  std::string libraryVersion() const override { return "Eigen " + std::to_string(EIGEN_WORLD_VERSION) + "." +
                                                       std::to_string(EIGEN_MAJOR_VERSION) + " LDLT (example)"; }
  void reserve(Eigen::Index n, Eigen::Index m) override { kkt_.resize(n + m, n + m); rhs_.resize(n + m); }
  void resetWarmStart() override {}
  bool supportsWarmStart() const override { return false; }

 protected:
  void solveImpl(const qp::QpProblem& p, qp::QpResult& r) override {
    const Eigen::Index n = p.numVariables(), m = p.numConstraints();
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!qp::isInfiniteBound(p.lb[i]) || !qp::isInfiniteBound(p.ub[i])) return refuse(r);
    }
    for (Eigen::Index i = 0; i < m; ++i) {
      if (p.lbA[i] != p.ubA[i]) return refuse(r);
    }
    if (kkt_.rows() != n + m) reserve(n, m);
    // [H A'; A 0] [x; y] = [-g; b]: stationarity H x + g + A' y = 0 in telewalk's sign convention.
    kkt_.setZero();
    kkt_.topLeftCorner(n, n) = p.H;
    kkt_.topRightCorner(n, m) = p.A.transpose();
    kkt_.bottomLeftCorner(m, n) = p.A;
    rhs_.head(n) = -p.g;
    rhs_.tail(m) = p.lbA;
    const Eigen::VectorXd z = kkt_.fullPivLu().solve(rhs_);
    r.x = z.head(n);
    r.y_A = z.tail(m);
    r.y_bounds.setZero();
    r.iterations = 1;
    r.status = qp::QpStatus::Solved;  // a claim: QpSolver::solve() checks it against the residuals
    r.message = "KKT system solved";
  }
  const qp::CommonOptions& common() const override { return common_; }

 private:
  void refuse(qp::QpResult& r) {
    r.status = qp::QpStatus::NumericalFailure;
    r.message = "kkt-equality: handles equality-constrained problems only (no bounds, lbA == ubA)";
  }
  Eigen::MatrixXd kkt_;
  Eigen::VectorXd rhs_;
  qp::CommonOptions common_;
};

int main() {
  qp::registerSolver("kkt-equality", [](const qp::SolverSettings& settings) {
    if (!settings.empty()) throw std::invalid_argument("kkt-equality: takes no settings");
    return std::make_unique<KktEqualitySolver>();
  });
  // Found by name, like the built-in backends...
  auto solver = qp::makeSolver("kkt-equality");
  // ...and from a [solver] table, as a controller config would name it.
  const auto file = telewalk::io::ConfigFile::parse("[solver]\nname = \"kkt-equality\"\n", "inline.toml");
  auto from_config = telewalk::control::makeSolverFromConfig(file.root().table("solver"));

  // minimise |x - (1, 2, 3)|^2 / 2  s.t.  x0 + x1 + x2 = 3   -> x = (0, 1, 2)
  qp::QpProblem p(3, 1);
  p.H.setIdentity();
  p.g << -1, -2, -3;
  p.A << 1, 1, 1;
  p.lbA << 3;
  p.ubA << 3;
  const qp::QpResult& r = from_config->solve(p);
  std::printf("%s: %s, x = (%.6f, %.6f, %.6f), residuals primal %.1e dual %.1e gap %.1e\n", std::string(from_config->name()).c_str(),
              std::string(qp::toString(r.status)).c_str(), r.x[0], r.x[1], r.x[2], r.residuals.primal, r.residuals.dual,
              r.residuals.gap);
  const bool solved = r.status == qp::QpStatus::Solved && (r.x - Eigen::Vector3d(0, 1, 2)).norm() < 1e-9;

  p.lb[0] = 0.5;  // an inequality: this backend does not handle it, and says so
  const qp::QpResult& r2 = solver->solve(p);
  std::printf("with a bound: %s (%s)\n", std::string(qp::toString(r2.status)).c_str(), r2.message.c_str());
  std::printf("registered backends:");
  for (const auto& n : qp::registeredSolvers()) std::printf(" %s", n.c_str());
  std::printf("\n");
  return solved && r2.status != qp::QpStatus::Solved ? 0 : 1;
}
