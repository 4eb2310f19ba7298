#pragma once
/// @file dcm_controller.hpp
/// The paper's DCM instantaneous controller:
///   r_zmp_ref = xi_ref - xi_ref_d / omega + Kp (xi - xi_ref) + Ki int(xi - xi_ref),  Kp > I, Ki >= 0,
/// with diagonal gains. Optionally the ZMP is projected onto the support polygon of the feet in
/// contact ([feet] zmp_box); the integral then stops (conditional integration: a component keeps
/// integrating only if that shrinks it) and is clamped to +-integral_limit (anti-windup).
/// Error dynamics without saturation: e_d = omega (I - Kp) e - omega Ki int(e).
#include "control/dcm_tracking_controller.hpp"

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

class DcmController final : public DcmTrackingController {
 public:
  /// Table [dcm_controller] (its `type` key is read by SimplifiedModelController).
  struct Options {
    Eigen::Vector2d kp{1.8, 1.8};     ///< > 1 each (Kp > I); the public runs used 1.1-1.2 (too slow for 5 mm in 1 s)
    Eigen::Vector2d ki{0.0, 0.0};     ///< >= 0 each, 1/s
    double integral_limit = 0.02;     ///< m s, clamp of each integral component
    bool saturate_zmp = true;         ///< project onto the support polygon ([feet] zmp_box)

    /// @throws io::ConfigError naming the key (e.g. "dcm_controller.kp[1]: ... Kp > I").
    static Options fromConfig(const io::ConfigTable& table);
  };

  /// @param control_period_s integration step of the integral term.
  DcmController(const Options& options, double control_period_s);

  std::string_view name() const override { return "instantaneous"; }
  void reset(const Eigen::Vector2d& zmp_W) override;
  const DcmControlOutput& update(const DcmControlInput& input) override;

  /// The law at one instant without the plan object (used by the MPC's fallback).
  const DcmControlOutput& compute(const trajectory::DcmState& reference, const Eigen::Vector2d& dcm_W, double omega,
                                  const trajectory::SupportPolygon* polygon);

  const Options& options() const { return options_; }
  const Eigen::Vector2d& integral() const { return integral_; }

 private:
  Options options_;
  double dt_;
  Eigen::Vector2d integral_ = Eigen::Vector2d::Zero();
  trajectory::SupportPolygon polygon_;
};

}  // namespace telewalk::control
