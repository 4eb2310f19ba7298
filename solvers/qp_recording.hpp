#pragma once
/// @file qp_recording.hpp
/// Recording the QPs a controller solves, and reading them back for replay.
///
/// Folder layout written by QpRecorder::write(dir):
///   dir/index.csv     one header line, then one line per QP:
///                     seq,time_s,file,status,iterations,solve_time_s,objective,n,m,solver
///                     (doubles with 17 significant digits, so they read back exactly)
///   dir/qp_NNNNNN.mat the QP in the Maros-Meszaros layout of writeMarosMeszaros() (P, q, r, A, l, u;
///                     A = [the m general rows; one identity row per variable with a finite bound],
///                     infinities as +-1e20), so readMarosMeszaros(), `telewalk qp solve` and
///                     scipy.io.loadmat read it as any Maros-Meszaros file. Extra variables (ignored by
///                     those readers): x (n), y_A (m), y_bounds (n) = the solution the controller got
///                     (also its warm start for the next QP), m_general (scalar m), seq, time_s,
///                     status (QpStatus as a number), iterations, solve_time_s, objective.
///
/// Round trip: H, g, A, lbA/ubA, lb/ub read back bitwise equal (as values: -0.0 in H or A comes back
/// as +0.0), provided H is exactly symmetric and no general row has a single nonzero (such a row
/// would come back as a bound, see maros_meszaros.hpp; readQpFile() reports it through m_general).
///
/// In the loop: QpRecorder::record() only copies into slots preallocated by the constructor (no
/// allocation, no I/O); a full recorder counts the QP as dropped. Files are written after the run.
#include "solvers/qp_problem.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace telewalk::qp {

/// One recorded QP and what the recording says about its solve.
struct RecordedQp {
  QpProblem problem;
  long seq = 0;
  double time_s = 0;
  QpStatus status = QpStatus::NotSolved;
  int iterations = -1;
  double solve_time_s = -1;
  double objective = 0;
  Eigen::VectorXd x, y_A, y_bounds;  ///< empty when the file carries no solution
  bool has_solution = false;
  Eigen::Index recorded_general_rows = -1;  ///< m_general from the file, -1 when absent
  std::string file;  ///< path it was read from
};

class QpRecorder {
 public:
  /// Preallocates `capacity` slots for QPs of n variables and m general rows (pages touched here).
  QpRecorder(std::size_t capacity, Eigen::Index n, Eigen::Index m);

  /// Copies the QP and its result into the next slot. Returns false (and counts a drop) when the
  /// recorder is full or the sizes differ from (n, m). Does not allocate.
  bool record(double time_s, const QpProblem& problem, const QpResult& result);

  std::size_t size() const { return used_; }
  std::size_t dropped() const { return dropped_; }

  /// Writes every recorded QP and index.csv into `dir` (created if needed). `solver` goes into the
  /// index. @throws std::runtime_error naming the file on an I/O error.
  void write(const std::string& dir, const std::string& solver) const;

 private:
  std::vector<RecordedQp> slots_;
  Eigen::Index n_, m_;
  std::size_t used_ = 0, dropped_ = 0;
};

/// Reads one .mat file: the problem via readMarosMeszaros(), plus the recorder's extra variables when
/// present. @throws std::runtime_error("<path>: <reason>").
RecordedQp readQpFile(const std::string& path);

/// The files of a folder in order: those listed in dir/index.csv if it exists, else every *.mat file
/// sorted by name. @throws std::runtime_error if the folder has none.
std::vector<std::string> listQpFiles(const std::string& dir);

/// QpStatus from its number as stored in the files (out of range: NotSolved).
QpStatus statusFromCode(int code);

}  // namespace telewalk::qp
