#include "runtime/qp_streams.hpp"

#include <filesystem>

namespace telewalk::runtime {

QpStreamRecorder::QpStreamRecorder(const control::WalkingController& controller, std::size_t capacity)
    : controller_(controller),
      wbqp_(capacity, controller.wholeBodyProblem().numVariables(), controller.wholeBodyProblem().numConstraints()) {
  if (const control::DcmMpc* mpc = controller.dcmMpc()) {
    mpc_ = std::make_unique<qp::QpRecorder>(capacity, mpc->problem().numVariables(), mpc->problem().numConstraints());
  }
}

void QpStreamRecorder::record(double t_s) {
  wbqp_.record(t_s, controller_.wholeBodyProblem(), controller_.wholeBodyResult());
  // On a worker thread the MPC's QP is the worker's and changes while the loop runs: its stream is
  // not recorded then (run without [runtime] worker_thread to record it).
  if (mpc_ && !controller_.dcmMpc()->onWorker())
    mpc_->record(t_s, controller_.dcmMpc()->problem(), controller_.dcmMpc()->lastResult());
}

void QpStreamRecorder::write(const std::string& dir, const std::string& solver) const {
  wbqp_.write(dir, solver);
  if (mpc_) mpc_->write((std::filesystem::path(dir) / "mpc").string(), solver);
}

long QpStreamRecorder::recorded() const {
  return static_cast<long>(wbqp_.size() + (mpc_ ? mpc_->size() : 0));
}

long QpStreamRecorder::dropped() const {
  return static_cast<long>(wbqp_.dropped() + (mpc_ ? mpc_->dropped() : 0));
}

}  // namespace telewalk::runtime
