#pragma once
/// @file dcm_trajectory.hpp
/// The DCM plan of a footstep plan (paper section 2), with the ZMP and CoM references that go with it.
///
/// LIPM: x_dd = omega^2 (x - r_zmp), xi = x + x_d / omega, omega = sqrt(g / h_com); so
/// xi_d = omega (xi - r_zmp) and x_d = omega (xi - x).
/// - Single support i: xi(t) = z_i + e^(omega (t - tau_i)) (X_i - z_i) with z_i the ZMP point of the
///   stance foot; X_i = xi(tau_i) come from a backward recursion that ends at rest at the final
///   mid-feet ZMP point (tau_i: the instant inside double support i where a piecewise-constant ZMP
///   would switch feet, at `transition_ratio` of it).
/// - Double support: a polynomial meeting the exponential pieces on both sides in position and
///   velocity (cubic, the paper's choice) or in position, velocity and acceleration (quintic). The
///   first double support starts from the given initial state (a merge point of the previous plan).
///   The ZMP in double support is xi - xi_d / omega.
/// - CoM: the exact solution of x_d = omega (xi - x) from the initial CoM, piece by piece.
/// Continuity at phase boundaries: DCM C1 (cubic) or C2 (quintic); ZMP C0 (cubic: its rate jumps at
/// the ends of each double support) or C1 (quintic); CoM C2 (cubic) or C3 (quintic).
/// Evaluation is analytic (any control period) and allocation free; compute() reuses its buffers.
#include "trajectory/footstep_plan.hpp"

#include <array>
#include <vector>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::trajectory {

/// Planar (x, y in W) reference state of the simplified model at one instant. SI units.
struct DcmState {
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_acceleration = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();
  Eigen::Vector2d zmp_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d com = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_acceleration = Eigen::Vector2d::Zero();
};

class DcmTrajectory {
 public:
  enum class Interpolation { Cubic, Quintic };

  /// Table [dcm].
  struct Options {
    double com_height = 0.53;   ///< m, constant CoM height of the LIPM (iCub 2.5)
    double gravity = 9.81;      ///< m/s^2
    Eigen::Vector2d zmp_offset{0.015, 0.0};  ///< m, nominal ZMP in the LEFT sole frame (y mirrored for the right)
    Interpolation ds_interpolation = Interpolation::Cubic;  ///< "cubic" (paper) or "quintic"
    double transition_ratio = 0.5;  ///< in (0, 1): virtual ZMP switch instant inside a double support

    static Options fromConfig(const io::ConfigTable& table);
    double omega() const;  ///< 1/s, sqrt(g / h)
  };

  /// DCM state at the start of a plan.
  struct InitialState {
    Eigen::Vector2d dcm = Eigen::Vector2d::Zero();
    Eigen::Vector2d dcm_velocity = Eigen::Vector2d::Zero();
    Eigen::Vector2d dcm_acceleration = Eigen::Vector2d::Zero();  ///< used by the quintic only
    Eigen::Vector2d com = Eigen::Vector2d::Zero();

    static InitialState atRest(const Eigen::Vector2d& p) { return {p, {0, 0}, {0, 0}, p}; }
    static InitialState from(const DcmState& s) { return {s.dcm, s.dcm_velocity, s.dcm_acceleration, s.com}; }
  };

  explicit DcmTrajectory(const Options& options);
  const Options& options() const { return options_; }
  double omega() const { return omega_; }

  /// Nominal ZMP point of `foot` standing at `pose`.
  Eigen::Vector2d zmpPoint(Foot foot, const PlanarPose& pose) const;

  /// Builds the pieces for `plan` from `initial` (the state at plan.t_start_s). Reserves for
  /// `max_steps` steps on first use; afterwards allocation free for plans up to that size.
  void compute(const FootstepPlan& plan, const InitialState& initial);

  /// State at time t (clamped to the plan start). O(log pieces), allocation free.
  DcmState evaluate(double t) const;

  /// Pieces, for continuity checks: piece i covers [pieceStart(i), pieceStart(i+1)); the last is
  /// the standing piece after t_end.
  int numPieces() const { return static_cast<int>(pieces_.size()); }
  double pieceStart(int i) const { return pieces_[i].t0; }
  /// Evaluates piece i's formula at t (also outside its interval: one-sided limits at boundaries).
  DcmState evaluatePiece(int i, double t) const;

  void reserve(int max_steps) { pieces_.reserve(2 * max_steps + 2); }

 private:
  struct Piece {
    double t0 = 0.0;
    bool exponential = false;
    Eigen::Vector2d z = Eigen::Vector2d::Zero();  // exponential: xi = z + c e^(omega (t - tau))
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    double tau = 0.0;
    std::array<Eigen::Vector2d, 6> p{};  // polynomial in s = t - t0
    std::array<Eigen::Vector2d, 6> q{};  // CoM particular solution (polynomial pieces)
    Eigen::Vector2d d = Eigen::Vector2d::Zero();  // CoM homogeneous term d e^(-omega s)
  };
  struct Boundary {
    Eigen::Vector2d p, v, a;
  };
  void addPolynomial(double t0, double t1, const Boundary& from, const Boundary& to);
  void addExponential(double t0, const Eigen::Vector2d& z, const Eigen::Vector2d& X, double tau);
  Eigen::Vector2d comParticular(const Piece& piece, double t) const;

  Options options_;
  double omega_;
  std::vector<Piece> pieces_;
};

}  // namespace telewalk::trajectory
