#pragma once
// The QP streams of a controller run for --record-qp: every whole-body QP into DIR/, and, when the
// DCM MPC runs, every MPC QP into DIR/mpc/ (same layout, see solvers/qp_recording.hpp). Slots are
// preallocated here; record() only copies (no allocation, no I/O); write() runs after the loop.
#include <memory>
#include <string>

#include "control/walking_controller.hpp"
#include "solvers/qp_recording.hpp"

namespace telewalk::runtime {

class QpStreamRecorder {
 public:
  QpStreamRecorder(const control::WalkingController& controller, std::size_t capacity);

  /// Copies this cycle's QPs (after controller.step()).
  void record(double t_s);
  /// Writes DIR/ (whole-body QPs) and DIR/mpc/ (MPC QPs, when the MPC ran).
  void write(const std::string& dir, const std::string& solver) const;

  long recorded() const;
  long dropped() const;

 private:
  const control::WalkingController& controller_;
  qp::QpRecorder wbqp_;
  std::unique_ptr<qp::QpRecorder> mpc_;
};

}  // namespace telewalk::runtime
