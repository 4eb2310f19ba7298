#pragma once
/// @file dcm_mpc.hpp
/// DCM model-predictive controller: a receding-horizon QP on the discrete DCM dynamics
///   xi_{k+1} = a xi_k + (1 - a) u_k,  a = e^(omega dT),  k = 0..N-1, xi_0 the measured DCM,
/// over the ZMPs u_0..u_{N-1} (n = 2N variables, x/y interleaved: u_k = (x_{2k}, x_{2k+1})), u_k held
/// over sample k = [t + k dT, t + (k+1) dT):
///   min  sum_k Q_k |xi_k - xi_ref(t + k dT)|^2 + W sum_k |u_k - u_ref,k|^2 + R sum_k |u_k - u_{k-1}|^2
///   s.t. u_k inside the support polygon valid over ALL of sample k, for every k
///        (each polygon as <= 8 half planes: m = 8N rows, unused rows have infinite bounds),
/// Q_k = dcm_weight (+ terminal_dcm_weight at k = N), u_{-1} the ZMP applied last cycle, and
/// u_ref,k = (xi_ref,k+1 - a xi_ref,k) / (1 - a) the constant ZMP that takes the planned DCM from
/// sample k to k+1 (a weighted mean of the plan's ZMP over the sample): on the plan, the QP's answer
/// is the plan. The polygon of a sample is that of its start or of its end, whichever has fewer feet
/// in contact (the stance foot when the sample reaches into a single support), so a u_k held over the
/// whole sample never sits under a foot that lifts or has not landed (a phase shorter than dT inside
/// one sample is not seen: the planner's phases are >= 0.25 s).
///
/// Why W (zmp_weight): without it the QP nearly meets the DCM reference one sample ahead, a gain
/// du_0/dxi_0 of 5.9 (a / (a - 1) = 6.3 is the one-sample deadbeat; the DCM error closes at ~21/s),
/// re-solved every control cycle. Against a servo and a measured DCM that lag, that loop rang at
/// 50 Hz: u_0 alternated by 2-5 cm from one 10 ms cycle to the next (the simplified-model chain test,
/// R = 0.001), and the CoM acceleration it commanded implied ZMPs up to 0.19 m outside the feet. A
/// larger R alone (0.01) stopped that ringing but not on the Simbody robot (walk_short: RMS change per
/// cycle 17 mm, against 7.4 mm for the instantaneous law). W = 1 lowers the gain to 2.15 (closing at
/// ~5/s, near the instantaneous law's omega (Kp - 1) = 3.4/s): 6.3 mm max in the chain test, 8.8 mm
/// RMS on the Simbody robot (dcm_mpc_test, simplified_model_test, mpc_walk_test).
///
/// The DCM states are condensed out, so H is dense, constant (omega, dT, N and the weights only) and
/// built once in the constructor. Each cycle writes g in place from the measured DCM and the planned
/// DCM preview; the constraint rows of sample k are rewritten in place only when the contact phase
/// (or plan) of its polygon changes. Solved by the backend named in [dcm_mpc] solver through
/// qp::makeSolver; if it fails, the saturated instantaneous law is used for that cycle
/// (solver_ok = false). Re-solved every control cycle (the plan is analytic, so the horizon starts
/// at the current time at any control period). In the loop u_0 is held for one control period, not
/// dT, so the loop applies the plan's ZMP at t + (u_0 - u_ref,0): the QP's feedback on the plan's ZMP
/// now (u_ref,0 is the plan's mean over dT, ~v dT / 2 ahead; applied as is, the LIPM walk tracked with a
/// 6 mm offset, now 2.0 mm). The ZMP applied is checked against the support polygon at t and projected
/// onto it if outside (zmp_demanded_W keeps the unprojected one).
///
/// On a worker thread (runOnWorker()): update() takes an MpcSample of the plan and the state (the
/// DCM preview, each sample's support polygon) on the loop's thread and hands it over; the worker
/// solves it (serveWorker()) and hands the ZMP sequence back, both through wait-free triple buffers.
/// The loop applies the newest solution at its own time (u_k of the sample containing t): usually
/// the solve of the previous cycle, corrected by the instantaneous law's Kp times the difference of
/// the measured DCM to the one the solution predicts for now, and kept in the support polygon.
/// Without a solution yet, a failed one, or one older than the horizon, the loop uses the saturated
/// instantaneous law (counted).
///
/// Default horizon: dT = 0.04 s, N = 25 (1.0 s, n = 50, m = 200). The horizon must cover more than
/// one step (0.8 s) so the next foot's polygon is in view, and the ZMP box constraint is imposed on
/// all 25 samples. The public 2 s x 10 ms (n = 400) does not fit a dense QP at 100 Hz; 0.05 s x 20
/// left a 8 mm tracking floor at R = 0.05 and 3.4 mm at R = 0.001 in the LIPM tests, 0.04 s x 25
/// gives 2 mm, and its active-set cycle is ~30 us median, ~60 us p99 here (bench_trajectory).
#include "control/dcm_controller.hpp"
#include "control/dcm_tracking_controller.hpp"
#include "solvers/qp_problem.hpp"
#include "solvers/qp_solver.hpp"
#include "solvers/solver_settings.hpp"
#include "control/worker_stats.hpp"
#include "io/triple_buffer.hpp"
#include "trajectory/support_polygon.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace telewalk::io {
class ConfigTable;
}

namespace telewalk::control {

/// What one MPC solve takes from the control loop: the measured DCM, the last ZMP applied, the DCM
/// preview and each sample's support polygon (with the plan revision and phase it came from).
struct MpcSample {
  std::uint64_t sequence = 0;
  double t_s = 0.0;
  Eigen::Vector2d dcm_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d u_prev_W = Eigen::Vector2d::Zero();
  Eigen::VectorXd ref_x, ref_y;              ///< planned DCM at samples 1..N
  Eigen::VectorXd zmp_ref_x, zmp_ref_y;      ///< u_ref of samples 0..N-1 (the plan's ZMP over each sample)
  std::vector<trajectory::SupportPolygon> polygons;  ///< ZMP-box polygon of samples 0..N-1
  std::vector<std::uint64_t> keys;           ///< (plan revision, phase) of each polygon
};

/// One MPC solve's result: the ZMP sequence u_0..u_{N-1} (x/y interleaved) from sample time t_s.
struct MpcSolution {
  std::uint64_t sequence = 0;                ///< of the MpcSample solved
  double t_s = 0.0;
  Eigen::Vector2d dcm_W = Eigen::Vector2d::Zero();  ///< the measured DCM it started from
  bool ok = false;                           ///< the QP was solved
  Eigen::VectorXd u;
  int iterations = 0;
  double solve_time_s = 0.0;
};

class DcmMpc final : public DcmTrackingController {
 public:
  /// Table [dcm_mpc]; sub-table [dcm_mpc.solver_settings] goes to the backend as SolverSettings.
  struct Options {
    double sampling_s = 0.04;           ///< s, dT of the MPC (coarser than the control period)
    int horizon_samples = 25;           ///< N: horizon N dT = 1 s
    double dcm_weight = 1.0;            ///< Q, 1/m^2
    double terminal_dcm_weight = 10.0;  ///< added to Q on the last sample, 1/m^2
    double zmp_weight = 1.0;            ///< W on the ZMP's distance to the plan's, 1/m^2 (0: none)
    double zmp_increment_weight = 0.001; ///< R, 1/m^2
    std::string solver = "active-set";  ///< a qp::makeSolver name
    qp::SolverSettings solver_settings; ///< backend options

    /// @throws io::ConfigError naming the key (also for an unknown solver or bad solver settings).
    static Options fromConfig(const io::ConfigTable& table);
  };

  /// Builds H, reserves the problem and the solver. @throws std::invalid_argument (unknown solver).
  /// @param fallback gains of the instantaneous law used when the QP fails.
  DcmMpc(const Options& options, double omega, const DcmController::Options& fallback, double control_period_s);

  std::string_view name() const override { return "mpc"; }
  void reset(const Eigen::Vector2d& zmp_W) override;
  const DcmControlOutput& update(const DcmControlInput& input) override;

  const Options& options() const { return options_; }
  const qp::QpProblem& problem() const { return problem_; }
  const qp::QpResult& lastResult() const { return solver_->result(); }
  const qp::QpSolver& solver() const { return *solver_; }
  /// Predicted DCM at sample k = 1..N of the last solve.
  Eigen::Vector2d predictedDcm(int k) const;
  /// Number of constraint-row rebuilds since construction (they happen on contact changes only).
  std::int64_t rowRebuilds() const { return row_rebuilds_; }

  /// Moves the QP solve to a worker thread that calls serveWorker(); `doorbell` (may be null) is
  /// incremented and notified after each sample is handed over. Call before the first update().
  /// problem(), lastResult() and predictedDcm() then belong to the worker thread.
  void runOnWorker(std::atomic<std::uint32_t>* doorbell);
  bool onWorker() const { return on_worker_; }
  /// Worker thread: solves the newest sample if one arrived since the last call. Returns true if it did.
  bool serveWorker();
  const MpcWorkerStats& workerStats() const { return worker_stats_; }

 private:
  void writeRows(int k, const trajectory::SupportPolygon& polygon);
  /// The time of [t0, t0 + dT) whose contacts bound the ZMP over all of it (see the file comment).
  double supportTime(const trajectory::WalkingTrajectory& plan, double t0) const;
  void takeSample(const DcmControlInput& input, MpcSample& sample);
  void solveSample(const MpcSample& sample, MpcSolution& solution);
  void applySolution(const DcmControlInput& input, const MpcSolution* solution);

  Options options_;
  double omega_;
  int N_;
  double a_, b_;
  Eigen::MatrixXd Phi_;     // N x N: xi_k = a^k xi_0 + sum_j Phi(k-1, j) u_j
  Eigen::VectorXd a_pow_;   // a^k, k = 1..N
  Eigen::VectorXd q_;       // Q_k
  Eigen::MatrixXd PhiTQ_;   // Phi' diag(Q)
  Eigen::VectorXd r_x_, r_y_;  // DCM references, samples 1..N
  Eigen::VectorXd tmp_x_, tmp_y_;
  qp::QpProblem problem_;
  std::unique_ptr<qp::QpSolver> solver_;
  std::vector<std::uint64_t> row_key_;  // (plan revision, phase) per sample
  Eigen::Vector2d u_prev_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d last_dcm_ = Eigen::Vector2d::Zero();
  DcmController fallback_;
  double fallback_period_s_;  // the control period
  Eigen::Vector2d fallback_gain_;  // the instantaneous law's Kp, on the DCM an older solution did not foresee
  trajectory::SupportPolygon polygon_;
  std::int64_t row_rebuilds_ = 0;
  // The loop's side: polygon cache by key, the sample and solution of the in-loop arrangement.
  std::vector<trajectory::SupportPolygon> loop_polygons_;
  std::vector<std::uint64_t> loop_keys_;
  MpcSample sample_;
  MpcSolution solution_;
  // The worker arrangement.
  bool on_worker_ = false;
  std::atomic<std::uint32_t>* doorbell_ = nullptr;
  std::uint64_t sequence_ = 0;
  std::unique_ptr<io::TripleBuffer<MpcSample>> samples_;
  std::unique_ptr<io::TripleBuffer<MpcSolution>> solutions_;
  MpcWorkerStats worker_stats_;
};

}  // namespace telewalk::control
