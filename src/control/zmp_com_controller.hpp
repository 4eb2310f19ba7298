#pragma once
/// @file zmp_com_controller.hpp
/// The ZMP-CoM controller (paper section 2, after Choi et al.):
///   x_d* = x_d_ref - Kzmp (r_zmp_ref - r_zmp) + Kcom (x_ref - x),  Kcom > omega I, 0 < Kzmp < omega I,
/// diagonal gains; x_ref, x_d_ref are the planned CoM (the LIPM driven by the planned DCM),
/// r_zmp_ref the DCM controller's ZMP, r_zmp and x measured. Output: the CoM velocity the
/// whole-body QP tracks. Allocation free. The optional measured-ZMP filter is applied by
/// SimplifiedModelController (it owns the per-tick state).
#include <Eigen/Core>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

class ZmpComController {
 public:
  /// Table [zmp_com_controller].
  struct Options {
    Eigen::Vector2d k_zmp{3.0, 3.0};   ///< 1/s, 0 < k_zmp < omega
    Eigen::Vector2d k_com{10.0, 10.0}; ///< 1/s, k_com > omega
    /// Hz, first-order low-pass on the measured ZMP before it enters the law; 0 = none (the paper).
    /// The raw ZMP of a stiff position-controlled robot reflects this cycle's velocity command at
    /// once, and the loop gain of that path (servo damping * Kzmp / omega^2) exceeds 1 at 100 Hz:
    /// the command then alternates cycle to cycle (seen in tests/control/simplified_model_test.cpp).
    double measured_zmp_cutoff_hz = 2.0;

    /// @param omega the LIPM's omega (from [dcm] com_height), for the gain conditions.
    /// @throws io::ConfigError naming the key when a condition fails.
    static Options fromConfig(const io::ConfigTable& table, double omega);
    /// Empty if the gain conditions hold for `omega`, else "key: reason".
    std::string check(double omega) const;
  };

  explicit ZmpComController(const Options& options) : options_(options) {}
  const Options& options() const { return options_; }

  /// @return x_d*, m/s (x, y in W).
  Eigen::Vector2d computeComVelocity(const Eigen::Vector2d& zmp_ref_W, const Eigen::Vector2d& zmp_W,
                                     const Eigen::Vector2d& com_ref_W, const Eigen::Vector2d& com_velocity_ref_W,
                                     const Eigen::Vector2d& com_W) const {
    return com_velocity_ref_W - options_.k_zmp.cwiseProduct(zmp_ref_W - zmp_W) +
           options_.k_com.cwiseProduct(com_ref_W - com_W);
  }

 private:
  Options options_;
};

}  // namespace telewalk::control
