#include "solvers/nlp/problem_families.hpp"

#include <cmath>
#include <stdexcept>

namespace telewalk::nlp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Small problems with a dense Jacobian (row-major triplets) and a dense lower-triangle Hessian; the
// derived class fills full matrices, sized once here.
class DenseProblem : public NlpProblem {
 public:
  DenseProblem(int n, int m) : n_(n), m_(m), jacobian_(m, n), hessian_(n, n) {}

  NlpDimensions dimensions() const override {
    NlpDimensions d;
    d.variables = n_;
    d.constraints = m_;
    d.jacobian_nonzeros = n_ * m_;
    d.hessian = HessianSource::Exact;
    d.hessian_nonzeros = n_ * (n_ + 1) / 2;
    return d;
  }
  void jacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override {
    for (int i = 0, k = 0; i < m_; ++i)
      for (int j = 0; j < n_; ++j, ++k) {
        rows(k) = i;
        cols(k) = j;
      }
  }
  void hessianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override {
    for (int i = 0, k = 0; i < n_; ++i)
      for (int j = 0; j <= i; ++j, ++k) {
        rows(k) = i;
        cols(k) = j;
      }
  }
  bool jacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) override {
    jacobian(x, jacobian_);
    for (int i = 0, k = 0; i < m_; ++i)
      for (int j = 0; j < n_; ++j, ++k) values(k) = jacobian_(i, j);
    return true;
  }
  bool hessianValues(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& y,
                     Eigen::Ref<Eigen::VectorXd> values) override {
    hessian_.setZero();
    hessian(x, sigma, y, hessian_);
    for (int i = 0, k = 0; i < n_; ++i)
      for (int j = 0; j <= i; ++j, ++k) values(k) = hessian_(i, j);
    return true;
  }

 protected:
  virtual void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) const = 0;
  /// Adds sigma hess f + sum y_i hess g_i into the lower triangle of H (zeroed before).
  virtual void hessian(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& y, Eigen::MatrixXd& H) const = 0;

  int n_, m_;

 private:
  Eigen::MatrixXd jacobian_, hessian_;
};

// Hock-Schittkowski 71: min x1 x4 (x1 + x2 + x3) + x3, x1 x2 x3 x4 >= 25, sum x^2 = 40, 1 <= x <= 5.
class Hs071 final : public DenseProblem {
 public:
  Hs071() : DenseProblem(4, 2) {}
  void bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd> gl,
              Eigen::Ref<Eigen::VectorXd> gu) const override {
    xl.setConstant(1.0);
    xu.setConstant(5.0);
    gl << 25.0, 40.0;
    gu << kInf, 40.0;
  }
  bool cost(const Eigen::VectorXd& x, double& f) override {
    f = x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2);
    return true;
  }
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << x(0) * x(3) + x(3) * (x(0) + x(1) + x(2)), x(0) * x(3), x(0) * x(3) + 1.0, x(0) * (x(0) + x(1) + x(2));
    return true;
  }
  bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << x.prod(), x.squaredNorm();
    return true;
  }

 protected:
  void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) const override {
    J.row(0) << x(1) * x(2) * x(3), x(0) * x(2) * x(3), x(0) * x(1) * x(3), x(0) * x(1) * x(2);
    J.row(1) = 2.0 * x.transpose();
  }
  void hessian(const Eigen::VectorXd& x, double s, const Eigen::VectorXd& y, Eigen::MatrixXd& H) const override {
    H(0, 0) = s * 2.0 * x(3);
    H(1, 0) = s * x(3);
    H(2, 0) = s * x(3);
    H(3, 0) = s * (2.0 * x(0) + x(1) + x(2));
    H(3, 1) = s * x(0);
    H(3, 2) = s * x(0);
    H(1, 0) += y(0) * x(2) * x(3);
    H(2, 0) += y(0) * x(1) * x(3);
    H(3, 0) += y(0) * x(1) * x(2);
    H(2, 1) += y(0) * x(0) * x(3);
    H(3, 1) += y(0) * x(0) * x(2);
    H(3, 2) += y(0) * x(0) * x(1);
    for (int j = 0; j < 4; ++j) H(j, j) += 2.0 * y(1);
  }
};

// Hock-Schittkowski 35: a convex quadratic, x1 + x2 + 2 x3 <= 3, x >= 0.
class Hs035 final : public DenseProblem {
 public:
  Hs035() : DenseProblem(3, 1) {}
  void bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd> gl,
              Eigen::Ref<Eigen::VectorXd> gu) const override {
    xl.setZero();
    xu.setConstant(kInf);
    gl << -kInf;
    gu << 3.0;
  }
  bool cost(const Eigen::VectorXd& x, double& f) override {
    f = 9.0 - 8.0 * x(0) - 6.0 * x(1) - 4.0 * x(2) + 2.0 * x(0) * x(0) + 2.0 * x(1) * x(1) + x(2) * x(2) +
        2.0 * x(0) * x(1) + 2.0 * x(0) * x(2);
    return true;
  }
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << -8.0 + 4.0 * x(0) + 2.0 * x(1) + 2.0 * x(2), -6.0 + 4.0 * x(1) + 2.0 * x(0), -4.0 + 2.0 * x(2) + 2.0 * x(0);
    return true;
  }
  bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << x(0) + x(1) + 2.0 * x(2);
    return true;
  }

 protected:
  void jacobian(const Eigen::VectorXd&, Eigen::MatrixXd& J) const override { J << 1.0, 1.0, 2.0; }
  void hessian(const Eigen::VectorXd&, double s, const Eigen::VectorXd&, Eigen::MatrixXd& H) const override {
    H(0, 0) = 4.0 * s;
    H(1, 0) = 2.0 * s;
    H(1, 1) = 4.0 * s;
    H(2, 0) = 2.0 * s;
    H(2, 2) = 2.0 * s;
  }
};

// Hock-Schittkowski 21: min 0.01 x1^2 + x2^2 - 100, 10 x1 - x2 >= 10, 2 <= x1 <= 50, -50 <= x2 <= 50.
class Hs021 final : public DenseProblem {
 public:
  Hs021() : DenseProblem(2, 1) {}
  void bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd> gl,
              Eigen::Ref<Eigen::VectorXd> gu) const override {
    xl << 2.0, -50.0;
    xu << 50.0, 50.0;
    gl << 10.0;
    gu << kInf;
  }
  bool cost(const Eigen::VectorXd& x, double& f) override {
    f = 0.01 * x(0) * x(0) + x(1) * x(1) - 100.0;
    return true;
  }
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << 0.02 * x(0), 2.0 * x(1);
    return true;
  }
  bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << 10.0 * x(0) - x(1);
    return true;
  }

 protected:
  void jacobian(const Eigen::VectorXd&, Eigen::MatrixXd& J) const override { J << 10.0, -1.0; }
  void hessian(const Eigen::VectorXd&, double s, const Eigen::VectorXd&, Eigen::MatrixXd& H) const override {
    H(0, 0) = 0.02 * s;
    H(1, 1) = 2.0 * s;
  }
};

// Hock-Schittkowski 40: min -x1 x2 x3 x4, x1^3 + x2^2 = 1, x1^2 x4 = x3, x4^2 = x2 (equalities only).
class Hs040 final : public DenseProblem {
 public:
  Hs040() : DenseProblem(4, 3) {}
  void bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd> gl,
              Eigen::Ref<Eigen::VectorXd> gu) const override {
    xl.setConstant(-kInf);
    xu.setConstant(kInf);
    gl << 1.0, 0.0, 0.0;
    gu << 1.0, 0.0, 0.0;
  }
  bool cost(const Eigen::VectorXd& x, double& f) override {
    f = -x.prod();
    return true;
  }
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << -x(1) * x(2) * x(3), -x(0) * x(2) * x(3), -x(0) * x(1) * x(3), -x(0) * x(1) * x(2);
    return true;
  }
  bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << x(0) * x(0) * x(0) + x(1) * x(1), x(0) * x(0) * x(3) - x(2), x(3) * x(3) - x(1);
    return true;
  }

 protected:
  void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) const override {
    J << 3.0 * x(0) * x(0), 2.0 * x(1), 0.0, 0.0,  //
        2.0 * x(0) * x(3), 0.0, -1.0, x(0) * x(0),  //
        0.0, -1.0, 0.0, 2.0 * x(3);
  }
  void hessian(const Eigen::VectorXd& x, double s, const Eigen::VectorXd& y, Eigen::MatrixXd& H) const override {
    H(1, 0) = -s * x(2) * x(3);
    H(2, 0) = -s * x(1) * x(3);
    H(3, 0) = -s * x(1) * x(2);
    H(2, 1) = -s * x(0) * x(3);
    H(3, 1) = -s * x(0) * x(2);
    H(3, 2) = -s * x(0) * x(1);
    H(0, 0) += y(0) * 6.0 * x(0) + y(1) * 2.0 * x(3);
    H(1, 1) += y(0) * 2.0;
    H(3, 0) += y(1) * 2.0 * x(0);
    H(3, 3) += y(2) * 2.0;
  }
};

// Rosenbrock with x1 <= 0.5: the bound is active at (0.5, 0.25), f = 0.25 (min over x2 leaves
// (1 - x1)^2, decreasing up to the bound).
class RosenbrockBounded final : public DenseProblem {
 public:
  RosenbrockBounded() : DenseProblem(2, 0) {}
  void bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd>,
              Eigen::Ref<Eigen::VectorXd>) const override {
    xl.setConstant(-kInf);
    xu << 0.5, kInf;
  }
  bool cost(const Eigen::VectorXd& x, double& f) override {
    const double a = x(1) - x(0) * x(0), b = 1.0 - x(0);
    f = 100.0 * a * a + b * b;
    return true;
  }
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    const double a = x(1) - x(0) * x(0);
    g << -400.0 * x(0) * a - 2.0 * (1.0 - x(0)), 200.0 * a;
    return true;
  }
  bool constraints(const Eigen::VectorXd&, Eigen::Ref<Eigen::VectorXd>) override { return true; }

 protected:
  void jacobian(const Eigen::VectorXd&, Eigen::MatrixXd&) const override {}
  void hessian(const Eigen::VectorXd& x, double s, const Eigen::VectorXd&, Eigen::MatrixXd& H) const override {
    H(0, 0) = s * (1200.0 * x(0) * x(0) - 400.0 * x(1) + 2.0);
    H(1, 0) = s * (-400.0 * x(0));
    H(1, 1) = s * 200.0;
  }
};

// x1^2 + x2^2 <= 1 and x1 + x2 >= 3: no point satisfies both.
class Infeasible final : public DenseProblem {
 public:
  Infeasible() : DenseProblem(2, 2) {}
  void bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd> gl,
              Eigen::Ref<Eigen::VectorXd> gu) const override {
    xl.setConstant(-10.0);
    xu.setConstant(10.0);
    gl << -kInf, 3.0;
    gu << 1.0, kInf;
  }
  bool cost(const Eigen::VectorXd& x, double& f) override {
    f = x.squaredNorm();
    return true;
  }
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g = 2.0 * x;
    return true;
  }
  bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override {
    g << x.squaredNorm(), x.sum();
    return true;
  }

 protected:
  void jacobian(const Eigen::VectorXd& x, Eigen::MatrixXd& J) const override {
    J.row(0) = 2.0 * x.transpose();
    J.row(1).setOnes();
  }
  void hessian(const Eigen::VectorXd&, double s, const Eigen::VectorXd& y, Eigen::MatrixXd& H) const override {
    H(0, 0) = H(1, 1) = 2.0 * s + 2.0 * y(0);
  }
};

template <class Problem>
std::unique_ptr<NlpProblem> withoutParameters(std::string_view family, const std::vector<double>& parameters) {
  if (!parameters.empty())
    throw std::invalid_argument("problem family \"" + std::string(family) + "\" takes no parameters, got " +
                                std::to_string(parameters.size()));
  return std::make_unique<Problem>();
}

struct Family {
  std::string_view name;
  std::unique_ptr<NlpProblem> (*make)(std::string_view, const std::vector<double>&);
};

std::unique_ptr<NlpProblem> makeUnicycle(std::string_view, const std::vector<double>& parameters) {
  return std::make_unique<UnicycleMpcProblem>(UnicycleMpcParameters::fromVector(parameters));
}

constexpr Family kFamilies[] = {
    {"hs071", &withoutParameters<Hs071>},
    {"hs035", &withoutParameters<Hs035>},
    {"hs021", &withoutParameters<Hs021>},
    {"hs040", &withoutParameters<Hs040>},
    {"rosenbrock_bounded", &withoutParameters<RosenbrockBounded>},
    {"infeasible", &withoutParameters<Infeasible>},
    {"unicycle_mpc", &makeUnicycle},
};

// Families registered by the layers above (registerProblemFamily()).
std::vector<std::pair<std::string, ProblemFactory>>& registeredFamilies() {
  static std::vector<std::pair<std::string, ProblemFactory>> families;
  return families;
}

}  // namespace

void registerProblemFamily(const std::string& family, ProblemFactory make) {
  if (family.empty() || family.find_first_of(" \t\n\r") != std::string::npos)
    throw std::invalid_argument("problem family name \"" + family + "\": expected a non-empty word");
  for (const Family& f : kFamilies)
    if (f.name == family) throw std::invalid_argument("problem family \"" + family + "\" is built in");
  for (auto& [name, factory] : registeredFamilies())
    if (name == family) {
      factory = std::move(make);
      return;
    }
  registeredFamilies().emplace_back(family, std::move(make));
}

std::unique_ptr<NlpProblem> makeFamilyProblem(std::string_view family, const std::vector<double>& parameters) {
  for (const Family& f : kFamilies)
    if (f.name == family) return f.make(family, parameters);
  for (const auto& [name, factory] : registeredFamilies())
    if (name == family) return factory(parameters);
  std::string known;
  for (const std::string& n : registeredProblemFamilies()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown NLP problem family \"" + std::string(family) + "\" (known: " + known + ")");
}

std::vector<std::string> registeredProblemFamilies() {
  std::vector<std::string> names;
  for (const Family& f : kFamilies) names.emplace_back(f.name);
  for (const auto& entry : registeredFamilies()) names.push_back(entry.first);
  return names;
}

// --- unicycle MPC ---

std::vector<double> UnicycleMpcParameters::toVector() const {
  return {static_cast<double>(knots), dt_s, initial[0], initial[1], initial[2], reference[0], reference[1],
          reference[2], w_state, w_control, v_max_m_s, omega_max_rad_s, exact_hessian ? 1.0 : 0.0};
}

UnicycleMpcParameters UnicycleMpcParameters::fromVector(const std::vector<double>& v) {
  if (v.size() != 13)
    throw std::invalid_argument("unicycle_mpc: expected 13 parameters (N, dt_s, initial[3], reference[3], w_state, "
                                "w_control, v_max, omega_max, exact_hessian), got " +
                                std::to_string(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw std::invalid_argument("unicycle_mpc: parameter " + std::to_string(i) + " is not finite");
  const auto require = [](bool ok, const char* what, double value) {
    if (!ok) throw std::invalid_argument(std::string("unicycle_mpc: ") + what + ", got " + std::to_string(value));
  };
  require(v[0] >= 1 && v[0] <= 10000 && std::floor(v[0]) == v[0], "N: expected an integer in [1, 10000]", v[0]);
  require(v[1] > 0.0 && v[1] <= 10.0, "dt_s: expected (0, 10]", v[1]);
  require(v[8] >= 0.0, "w_state: expected >= 0", v[8]);
  require(v[9] > 0.0, "w_control: expected > 0", v[9]);
  require(v[10] > 0.0, "v_max: expected > 0", v[10]);
  require(v[11] > 0.0, "omega_max: expected > 0", v[11]);
  require(v[12] == 0.0 || v[12] == 1.0, "exact_hessian: expected 0 or 1", v[12]);
  UnicycleMpcParameters p;
  p.knots = static_cast<int>(v[0]);
  p.dt_s = v[1];
  for (int i = 0; i < 3; ++i) {
    p.initial[i] = v[2 + static_cast<std::size_t>(i)];
    p.reference[i] = v[5 + static_cast<std::size_t>(i)];
  }
  p.w_state = v[8];
  p.w_control = v[9];
  p.v_max_m_s = v[10];
  p.omega_max_rad_s = v[11];
  p.exact_hessian = v[12] == 1.0;
  return p;
}

UnicycleMpcProblem::UnicycleMpcProblem(const UnicycleMpcParameters& p) : p_(p) {
  n_ = 5 * p.knots + 3;
  m_ = 3 * p.knots + 3;
}

void UnicycleMpcProblem::setInitialState(double p_x, double p_y, double theta) {
  p_.initial[0] = p_x;
  p_.initial[1] = p_y;
  p_.initial[2] = theta;
}

void UnicycleMpcProblem::setReference(double p_x, double p_y, double theta) {
  p_.reference[0] = p_x;
  p_.reference[1] = p_y;
  p_.reference[2] = theta;
}

void UnicycleMpcProblem::shiftOneKnot(Eigen::VectorXd& x) {
  // [s_0 u_0 ... s_N] moves five entries forward; the last control and state stay (repeated).
  for (Eigen::Index j = 0; j + 5 < x.size(); ++j) x(j) = x(j + 5);
}

void UnicycleMpcProblem::shiftMultipliersOneKnot(Eigen::VectorXd& y_g) {
  for (Eigen::Index i = 0; i + 3 < y_g.size(); ++i) y_g(i) = y_g(i + 3);
}

double UnicycleMpcProblem::costWeight(int j) const {
  if (j < 3) return 0.0;
  return j % 5 < 3 ? p_.w_state : p_.w_control;
}

NlpDimensions UnicycleMpcProblem::dimensions() const {
  NlpDimensions d;
  d.variables = n_;
  d.constraints = m_;
  d.jacobian_nonzeros = 3 + 11 * p_.knots;
  d.hessian = p_.exact_hessian ? HessianSource::Exact : HessianSource::None;
  d.hessian_nonzeros = p_.exact_hessian ? n_ + p_.knots : 0;
  d.residuals = n_ - 3;
  d.residual_jacobian_nonzeros = n_ - 3;
  return d;
}

void UnicycleMpcProblem::bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu,
                                Eigen::Ref<Eigen::VectorXd> gl, Eigen::Ref<Eigen::VectorXd> gu) const {
  xl.setConstant(-kInf);
  xu.setConstant(kInf);
  for (int k = 0; k < p_.knots; ++k) {
    const int u = controlIndex(k);
    xl(u) = -p_.v_max_m_s;
    xu(u) = p_.v_max_m_s;
    xl(u + 1) = -p_.omega_max_rad_s;
    xu(u + 1) = p_.omega_max_rad_s;
  }
  gl.setZero();
  gu.setZero();
  for (int i = 0; i < 3; ++i) gl(i) = gu(i) = p_.initial[i];
}

void UnicycleMpcProblem::jacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const {
  int k = 0;
  const auto add = [&](int r, int c) {
    rows(k) = r;
    cols(k) = c;
    ++k;
  };
  for (int i = 0; i < 3; ++i) add(i, i);
  for (int t = 0; t < p_.knots; ++t) {
    const int r = 3 + 3 * t, s = stateIndex(t), u = controlIndex(t), next = stateIndex(t + 1);
    add(r, next), add(r, s), add(r, s + 2), add(r, u);
    add(r + 1, next + 1), add(r + 1, s + 1), add(r + 1, s + 2), add(r + 1, u);
    add(r + 2, next + 2), add(r + 2, s + 2), add(r + 2, u + 1);
  }
}

void UnicycleMpcProblem::hessianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const {
  for (int j = 0; j < n_; ++j) rows(j) = cols(j) = j;
  for (int t = 0; t < p_.knots; ++t) {
    rows(n_ + t) = controlIndex(t);  // (v_t, theta_t): v after theta in the layout
    cols(n_ + t) = stateIndex(t) + 2;
  }
}

void UnicycleMpcProblem::residualJacobianStructure(Eigen::Ref<Eigen::VectorXi> rows,
                                                   Eigen::Ref<Eigen::VectorXi> cols) const {
  for (int i = 0; i < n_ - 3; ++i) {
    rows(i) = i;
    cols(i) = i + 3;
  }
}

namespace {
double referenceOf(const UnicycleMpcParameters& p, int j) { return j % 5 < 3 ? p.reference[j % 5] : 0.0; }
}  // namespace

bool UnicycleMpcProblem::cost(const Eigen::VectorXd& x, double& f) {
  f = 0.0;
  for (int j = 3; j < n_; ++j) {
    const double e = x(j) - referenceOf(p_, j);
    f += 0.5 * costWeight(j) * e * e;
  }
  return true;
}

bool UnicycleMpcProblem::costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> gradient) {
  for (int j = 0; j < n_; ++j) gradient(j) = costWeight(j) * (x(j) - referenceOf(p_, j));
  return true;
}

bool UnicycleMpcProblem::constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) {
  for (int i = 0; i < 3; ++i) g(i) = x(i);
  const double dt = p_.dt_s;
  for (int t = 0; t < p_.knots; ++t) {
    const int r = 3 + 3 * t, s = stateIndex(t), u = controlIndex(t), next = stateIndex(t + 1);
    const double theta = x(s + 2), v = x(u), omega = x(u + 1);
    g(r) = x(next) - x(s) - dt * v * std::cos(theta);
    g(r + 1) = x(next + 1) - x(s + 1) - dt * v * std::sin(theta);
    g(r + 2) = x(next + 2) - x(s + 2) - dt * omega;
  }
  return true;
}

bool UnicycleMpcProblem::jacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) {
  int k = 0;
  for (int i = 0; i < 3; ++i) values(k++) = 1.0;
  const double dt = p_.dt_s;
  for (int t = 0; t < p_.knots; ++t) {
    const int s = stateIndex(t), u = controlIndex(t);
    const double c = std::cos(x(s + 2)), sn = std::sin(x(s + 2)), v = x(u);
    values(k++) = 1.0, values(k++) = -1.0, values(k++) = dt * v * sn, values(k++) = -dt * c;
    values(k++) = 1.0, values(k++) = -1.0, values(k++) = -dt * v * c, values(k++) = -dt * sn;
    values(k++) = 1.0, values(k++) = -1.0, values(k++) = -dt;
  }
  return true;
}

bool UnicycleMpcProblem::hessianValues(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& y_g,
                                       Eigen::Ref<Eigen::VectorXd> values) {
  if (!p_.exact_hessian) return false;
  for (int j = 0; j < n_; ++j) values(j) = sigma * costWeight(j);
  const double dt = p_.dt_s;
  for (int t = 0; t < p_.knots; ++t) {
    const int r = 3 + 3 * t, s = stateIndex(t), u = controlIndex(t);
    const double c = std::cos(x(s + 2)), sn = std::sin(x(s + 2)), v = x(u);
    // Rows p_x and p_y: -dt v cos(theta) and -dt v sin(theta) curve in (theta, v).
    values(s + 2) += y_g(r) * dt * v * c + y_g(r + 1) * dt * v * sn;
    values(n_ + t) = y_g(r) * dt * sn - y_g(r + 1) * dt * c;
  }
  return true;
}

bool UnicycleMpcProblem::residuals(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> r) {
  for (int j = 3; j < n_; ++j) r(j - 3) = std::sqrt(costWeight(j)) * (x(j) - referenceOf(p_, j));
  return true;
}

bool UnicycleMpcProblem::residualJacobianValues(const Eigen::VectorXd&, Eigen::Ref<Eigen::VectorXd> values) {
  for (int j = 3; j < n_; ++j) values(j - 3) = std::sqrt(costWeight(j));
  return true;
}

}  // namespace telewalk::nlp
