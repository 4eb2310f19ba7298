#pragma once
// A problem that forwards to another and lets a test break one thing: sizes, bounds, a sparsity
// entry, a derivative value, or an evaluation.
#include "solvers/nlp/nlp_problem.hpp"

#include <functional>
#include <memory>

namespace telewalk::nlp::testing {

class TamperedProblem final : public NlpProblem {
 public:
  explicit TamperedProblem(std::unique_ptr<NlpProblem> inner) : inner_(std::move(inner)) {}

  std::function<void(NlpDimensions&)> on_dimensions;
  std::function<void(Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::VectorXd>,
                     Eigen::Ref<Eigen::VectorXd>)>
      on_bounds;
  std::function<void(Eigen::Ref<Eigen::VectorXi>, Eigen::Ref<Eigen::VectorXi>)> on_jacobian_structure;
  std::function<void(Eigen::Ref<Eigen::VectorXi>, Eigen::Ref<Eigen::VectorXi>)> on_hessian_structure;
  std::function<void(Eigen::Ref<Eigen::VectorXd>)> on_gradient;
  std::function<void(Eigen::Ref<Eigen::VectorXd>)> on_jacobian_values;
  std::function<void(Eigen::Ref<Eigen::VectorXd>)> on_hessian_values;
  bool fail_cost = false;

  NlpDimensions dimensions() const override {
    NlpDimensions d = inner_->dimensions();
    if (on_dimensions) on_dimensions(d);
    return d;
  }
  void bounds(Eigen::Ref<Eigen::VectorXd> xl, Eigen::Ref<Eigen::VectorXd> xu, Eigen::Ref<Eigen::VectorXd> gl,
              Eigen::Ref<Eigen::VectorXd> gu) const override {
    inner_->bounds(xl, xu, gl, gu);
    if (on_bounds) on_bounds(xl, xu, gl, gu);
  }
  void jacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override {
    inner_->jacobianStructure(rows, cols);
    if (on_jacobian_structure) on_jacobian_structure(rows, cols);
  }
  void hessianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override {
    inner_->hessianStructure(rows, cols);
    if (on_hessian_structure) on_hessian_structure(rows, cols);
  }
  void residualJacobianStructure(Eigen::Ref<Eigen::VectorXi> rows, Eigen::Ref<Eigen::VectorXi> cols) const override {
    inner_->residualJacobianStructure(rows, cols);
  }
  bool cost(const Eigen::VectorXd& x, double& f) override { return !fail_cost && inner_->cost(x, f); }
  bool costGradient(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> gradient) override {
    if (!inner_->costGradient(x, gradient)) return false;
    if (on_gradient) on_gradient(gradient);
    return true;
  }
  bool constraints(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) override { return inner_->constraints(x, g); }
  bool jacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) override {
    if (!inner_->jacobianValues(x, values)) return false;
    if (on_jacobian_values) on_jacobian_values(values);
    return true;
  }
  bool hessianValues(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& y_g,
                     Eigen::Ref<Eigen::VectorXd> values) override {
    if (!inner_->hessianValues(x, sigma, y_g, values)) return false;
    if (on_hessian_values) on_hessian_values(values);
    return true;
  }
  bool residuals(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> r) override { return inner_->residuals(x, r); }
  bool residualJacobianValues(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> values) override {
    return inner_->residualJacobianValues(x, values);
  }

 private:
  std::unique_ptr<NlpProblem> inner_;
};

}  // namespace telewalk::nlp::testing
