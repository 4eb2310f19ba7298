#pragma once
/// @file nlp_recording.hpp
/// Recorded NLPs: a callback problem cannot be written as data, so a record is its *family* and
/// parameter vector (problem_families.hpp rebuilds the problem) plus the initial guess the caller
/// gave, which is what `telewalk bench nlp` replays through every backend.
///
/// File format (text, one record per file, `nlp_NNNNNN.nlp`), version 1:
///
///     telewalk-nlp-record 1
///     family <name>
///     seq <integer>
///     time_s <number>
///     parameters <count>
///     <count numbers>
///     x0 <count>
///     <count numbers>
///     y_g0 <count>          (0: no multipliers given; else m)
///     <count numbers>
///     y_x0 <count>          (0 or n)
///     <count numbers>
///     end
///
/// Numbers are written with 17 significant digits (they read back bit for bit) and may be split over
/// any number of lines; every number must be finite. On read, the magic word, the version, each key in
/// this order, the counts (at most 10^7) and every number are checked, and nothing may follow `end`;
/// an error names the file and the line. readNlpRecord() does not build the problem:
/// makeRecordedProblem() does, and checks the guess sizes against it.

#include "solvers/nlp/nlp_problem.hpp"

#include <memory>
#include <string>
#include <vector>

namespace telewalk::nlp {

inline constexpr int kNlpRecordVersion = 1;

struct NlpRecord {
  std::string family;
  std::vector<double> parameters;
  Eigen::VectorXd x0;
  Eigen::VectorXd y_g0, y_x0;  ///< empty: not given
  long seq = 0;
  double time_s = 0.0;
  std::string file;  ///< the path it was read from (readNlpRecord)
};

/// Writes `record` to dir/nlp_<seq, six digits>.nlp (dir created if needed) and returns the path.
/// @throws std::invalid_argument for a family name with white space or a non-finite number,
///         std::runtime_error naming the file on an I/O error.
std::string writeNlpRecord(const std::string& dir, const NlpRecord& record);

/// @throws std::runtime_error("<file>:<line>: <reason>") on any deviation from the format.
NlpRecord readNlpRecord(const std::string& file);

/// The problem of a record, from the family registry. @throws std::runtime_error("<file>: <reason>")
/// when the family or its parameters are refused, or x0 / y_g0 / y_x0 do not fit its sizes.
std::unique_ptr<NlpProblem> makeRecordedProblem(const NlpRecord& record);

/// The *.nlp files of a folder, sorted by name. @throws std::runtime_error if there are none.
std::vector<std::string> listNlpRecords(const std::string& dir);

}  // namespace telewalk::nlp
