#pragma once
/// @file maros_meszaros.hpp
/// Reading and writing QPs in the Maros-Meszaros MATLAB v5 .mat layout of the public QP benchmark
/// suites (osqp_benchmarks / qpbenchmark): P (n x n, sparse or dense), q (n), r (scalar, optional),
/// A (m x n, sparse or dense), l (m), u (m); minimise 1/2 x'Px + q'x + r s.t. l <= Ax <= u;
/// |value| >= 1e20 means infinite.
///
/// Reading:
///  - vectors may be stored as rows or columns (scipy.io.savemat writes 1-D arrays as 1 x n);
///  - P is symmetrized: a symmetric P is taken as is; a P with only its upper (or only its lower)
///    triangle stored is read as that triangle of a symmetric matrix (H = P + P' - diag(P), the
///    OSQP convention); any other non-symmetric P becomes (P + P')/2, which keeps 1/2 x'Px;
///  - every row of A with exactly one nonzero c in column j (e.g. an identity row) becomes the
///    variable bound l/c <= x_j <= u/c (swapped for c < 0), intersected with earlier ones; the other
///    rows stay general rows in their order. So a general row with a single nonzero does not
///    survive a write/read round trip as a row (it comes back as a bound).
/// Writing: P full symmetric sparse, q, r, A = [general rows; identity rows of the variables with a
/// finite bound] sparse, l, u column vectors, infinities written as +-1e20.

#include "solvers/qp_problem.hpp"

#include <cstdint>
#include <string>

namespace telewalk::qp {

struct MarosMeszarosProblem {
  QpProblem problem;
  double r = 0.0;              ///< constant term of the objective
  Eigen::Index bound_rows = 0; ///< rows of A that were turned into variable bounds
};

/// What the reader accepts. The solvers are dense: a QP is refused, before any dense copy is made,
/// when n*n + m*n (H and A) exceed max_dense_doubles.
struct MatReadLimits {
  std::uintmax_t max_file_bytes = std::uintmax_t{1} << 30;  ///< 1 GiB; the largest Maros-Meszaros file is ~40 MB
  std::uintmax_t max_dense_doubles = std::uintmax_t{1} << 28;  ///< 2 GiB of doubles for H and A together
};

/// @throws std::runtime_error("<path>: <reason>") if the file cannot be opened, is not a regular file
///         or is larger than the limit, a field is missing or unreadable (truncated file), of the
///         wrong class (only real double, dense or sparse), of inconsistent size, holds NaN (or a
///         non-finite P, A, q, r), or the problem is too large for a dense solver.
/// `general_rows`: the first rows of A that stay general rows whatever their nonzeros (a telewalk
/// recording's m_general, so a recorded single-nonzero row is replayed as the row the controller
/// solved); the split above applies to the rest. 0: every row is split. More than A's rows: an error.
MarosMeszarosProblem readMarosMeszaros(const std::string& path, const MatReadLimits& limits = {},
                                       Eigen::Index general_rows = 0);

/// The structure of a MATLAB v5 file, checked before matio reads it (matio allocates what a tag
/// declares): every element inside its parent and the file, compressed elements inflating to at most
/// `max_inflated` bytes, only numeric, logical, char and sparse variables, none of more than
/// `max_elements` entries. Also for other readers of .mat files (the view's log reader).
/// @throws std::runtime_error("<path>: <reason>") on the first violation.
void checkMatStructure(const std::string& path, std::uintmax_t max_inflated, std::uintmax_t max_elements);

/// @throws std::runtime_error("<path>: <reason>") if the file cannot be written.
/// @pre problem.validate() is empty.
void writeMarosMeszaros(const std::string& path, const QpProblem& problem, double r = 0.0);

}  // namespace telewalk::qp
