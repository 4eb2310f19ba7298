#include "solvers/maros_meszaros.hpp"

#include <matio.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

namespace telewalk::qp {

namespace {

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw std::runtime_error(path + ": " + reason);
}

Eigen::Index dim(const matvar_t* v, int k) { return k < v->rank ? static_cast<Eigen::Index>(v->dims[k]) : 1; }

// The fields a file holds, for messages ("P, q, r").
std::string fieldNames(const std::string& path) {
  MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  std::string out;
  if (!mat) return out;
  for (int k = 0; k < 64; ++k) {
    VarPtr info(Mat_VarReadNextInfo(mat.get()));
    if (!info) break;
    out += (out.empty() ? "" : ", ") + std::string(info->name ? info->name : "?");
  }
  return out;
}

// Rows and columns of a field from its header, checked against the dense limit before its data is read.
std::pair<Eigen::Index, Eigen::Index> fieldSize(const std::string& path, mat_t* mat, const char* name, bool required,
                                                std::uintmax_t max_doubles, bool* present) {
  VarPtr info(Mat_VarReadInfo(mat, name));
  *present = info != nullptr;
  if (!info) {
    if (required) {
      const std::string names = fieldNames(path);
      fail(path, std::string("field ") + name + " is missing or unreadable (fields found: " +
                     (names.empty() ? "none" : names) + "; a truncated file?)");
    }
    return {0, 0};
  }
  if (info->rank != 2) fail(path, std::string("field ") + name + " has rank " + std::to_string(info->rank) + ", expected 2");
  const auto rows = static_cast<std::uintmax_t>(info->dims[0]), cols = static_cast<std::uintmax_t>(info->dims[1]);
  if (cols != 0 && rows > max_doubles / cols)
    fail(path, std::string("field ") + name + " is " + std::to_string(rows) + " x " + std::to_string(cols) +
                   ": a dense copy would need more than " + std::to_string(max_doubles) +
                   " doubles; too large for the dense solvers");
  return {static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols)};
}

// A real double matrix, dense or sparse, as a dense Eigen matrix.
Eigen::MatrixXd readMatrix(const std::string& path, mat_t* mat, const char* name, bool required,
                           std::uintmax_t max_doubles, bool* present = nullptr) {
  bool found = false;
  fieldSize(path, mat, name, required, max_doubles, &found);
  if (present != nullptr) *present = found;
  if (!found) return {};
  VarPtr var(Mat_VarRead(mat, name));
  if (!var) fail(path, std::string("field ") + name + " is unreadable (a truncated or corrupt file?)");
  if (var->rank != 2) fail(path, std::string("field ") + name + " has rank " + std::to_string(var->rank) + ", expected 2");
  if (var->isComplex) fail(path, std::string("field ") + name + " is complex, expected real double");
  const Eigen::Index rows = dim(var.get(), 0);
  const Eigen::Index cols = dim(var.get(), 1);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(rows, cols);
  if (var->class_type == MAT_C_SPARSE) {
    if (var->data_type != MAT_T_DOUBLE) fail(path, std::string("field ") + name + " is sparse but not double");
    const auto* sp = static_cast<const mat_sparse_t*>(var->data);
    if (sp == nullptr) return out;
    const auto* values = static_cast<const double*>(sp->data);
    if (static_cast<Eigen::Index>(sp->njc) < cols + 1 && cols > 0) {
      fail(path, std::string("field ") + name + " has a malformed sparse column index");
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      for (auto k = sp->jc[c]; k < sp->jc[c + 1]; ++k) {
        if (k >= sp->nir || k >= sp->ndata || static_cast<Eigen::Index>(sp->ir[k]) >= rows) {
          fail(path, std::string("field ") + name + " has a malformed sparse row index");
        }
        out(static_cast<Eigen::Index>(sp->ir[k]), c) += values[k];
      }
    }
    return out;
  }
  if (var->class_type != MAT_C_DOUBLE || var->data_type != MAT_T_DOUBLE) {
    fail(path, std::string("field ") + name + " is not a real double matrix (matio class " +
                   std::to_string(static_cast<int>(var->class_type)) + ")");
  }
  if (rows * cols > 0) {
    if (var->data == nullptr) fail(path, std::string("field ") + name + " has no data");
    out = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(var->data), rows, cols);
  }
  return out;
}

Eigen::VectorXd asVector(const std::string& path, const Eigen::MatrixXd& m, const char* name,
                         Eigen::Index expected) {
  if (m.size() == 0 && expected == 0) return Eigen::VectorXd(0);
  if (!(m.rows() == 1 || m.cols() == 1) || m.size() != expected) {
    fail(path, std::string("field ") + name + ": expected a vector of " + std::to_string(expected) +
                   " entries, got " + std::to_string(m.rows()) + " x " + std::to_string(m.cols()));
  }
  return Eigen::Map<const Eigen::VectorXd>(m.data(), expected);
}

double fromFile(double v) {
  if (v >= kInfinity) return std::numeric_limits<double>::infinity();
  if (v <= -kInfinity) return -std::numeric_limits<double>::infinity();
  return v;
}

double toFile(double v) {
  if (v >= kInfinity) return kInfinity;
  if (v <= -kInfinity) return -kInfinity;
  return v;
}

// Writes a dense matrix as a sparse double variable (column compressed).
void writeSparse(const std::string& path, mat_t* mat, const char* name, const Eigen::MatrixXd& m) {
  std::vector<mat_uint32_t> ir;
  std::vector<mat_uint32_t> jc(static_cast<std::size_t>(m.cols() + 1), 0);
  std::vector<double> data;
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    jc[static_cast<std::size_t>(c)] = static_cast<mat_uint32_t>(data.size());
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (m(r, c) != 0.0) {
        ir.push_back(static_cast<mat_uint32_t>(r));
        data.push_back(m(r, c));
      }
    }
  }
  jc[static_cast<std::size_t>(m.cols())] = static_cast<mat_uint32_t>(data.size());
  // matio wants nzmax >= 1 buffers.
  if (ir.empty()) {
    ir.push_back(0);
    data.push_back(0.0);
  }
  mat_sparse_t sp{};
  sp.nzmax = static_cast<mat_uint32_t>(data.size());
  sp.ir = ir.data();
  sp.nir = static_cast<mat_uint32_t>(jc.back());
  sp.jc = jc.data();
  sp.njc = static_cast<mat_uint32_t>(jc.size());
  sp.ndata = static_cast<mat_uint32_t>(jc.back());
  sp.data = data.data();
  size_t dims[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
  VarPtr var(Mat_VarCreate(name, MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims, &sp, MAT_F_DONT_COPY_DATA));
  if (!var || Mat_VarWrite(mat, var.get(), MAT_COMPRESSION_NONE) != 0) fail(path, std::string("cannot write ") + name);
}

void writeDense(const std::string& path, mat_t* mat, const char* name, const Eigen::VectorXd& v) {
  Eigen::VectorXd copy = v;
  size_t dims[2] = {static_cast<size_t>(v.size()), 1};
  VarPtr var(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, copy.data(), MAT_F_DONT_COPY_DATA));
  if (!var || Mat_VarWrite(mat, var.get(), MAT_COMPRESSION_NONE) != 0) fail(path, std::string("cannot write ") + name);
}

// --- MAT v5 structure, checked before matio reads the file -----------------------------------------
// matio allocates what a tag declares (a dimensions tag of 4 GB asked for 8.5 GB, found by
// fuzz_mat_reader). So every element must fit inside its parent and the file, compressed elements
// must inflate to at most a cap, and only numeric, logical, char and sparse variables are accepted
// (no struct, cell or object, whose fields nest).
constexpr std::uint32_t kMiMatrix = 14, kMiCompressed = 15;

std::uint32_t u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Checks one miMATRIX payload (the bytes after its tag).
void checkMatrixPayload(const std::string& path, const std::uint8_t* p, std::size_t size, std::size_t at,
                        std::uintmax_t max_elements) {
  std::size_t off = 0;
  int k = 0;
  while (off < size) {
    if (size - off < 8) fail(path, "malformed variable at byte " + std::to_string(at) + ": a cut element tag");
    std::uint32_t type = u32(p + off), nbytes = u32(p + off + 4);
    std::size_t step = 0;
    if ((type >> 16) != 0) {  // small data element: up to 4 bytes inside the tag
      nbytes = type >> 16;
      type &= 0xFFFF;
      if (nbytes > 4) fail(path, "malformed variable at byte " + std::to_string(at) + ": a small element of " + std::to_string(nbytes) + " bytes");
      step = 8;
    } else {
      if (nbytes > size - off - 8)
        fail(path, "malformed variable at byte " + std::to_string(at) + ": an element declares " + std::to_string(nbytes) +
                       " bytes, " + std::to_string(size - off - 8) + " remain (a truncated or corrupt file?)");
      step = 8 + ((static_cast<std::size_t>(nbytes) + 7) / 8) * 8;
    }
    if (k == 0) {  // array flags: the class is the low byte of the first word
      if (nbytes < 8) fail(path, "malformed variable at byte " + std::to_string(at) + ": no array flags");
      const std::uint32_t cls = u32(p + off + 8) & 0xFF;
      if (cls < 4 || cls > 15)
        fail(path, "variable at byte " + std::to_string(at) + ": matio class " + std::to_string(cls) +
                       " (struct, cell or object) is not accepted in a QP file");
    } else if (k == 1) {  // dimensions: miINT32, rank 2..8, at most max_elements entries in all
      if (type != 5 || nbytes < 8 || nbytes > 32 || nbytes % 4 != 0)
        fail(path, "malformed variable at byte " + std::to_string(at) + ": dimensions of type " + std::to_string(type) +
                       " and " + std::to_string(nbytes) + " bytes (expected miINT32, rank 2 to 8)");
      std::uintmax_t elements = 1;
      bool too_many = false;
      std::string shape;
      for (std::uint32_t d = 0; d < nbytes / 4; ++d) {
        std::int32_t dim;
        std::memcpy(&dim, p + off + 8 + 4 * d, 4);
        if (dim < 0) fail(path, "malformed variable at byte " + std::to_string(at) + ": a negative dimension");
        const auto ud = static_cast<std::uintmax_t>(dim);
        too_many = too_many || (ud != 0 && elements > max_elements / ud);
        elements = too_many ? elements : elements * ud;
        shape += (d == 0 ? "" : " x ") + std::to_string(dim);
      }
      if (too_many)
        fail(path, "the variable at byte " + std::to_string(at) + " is " + shape + ": a dense copy would need more than the " +
                       std::to_string(max_elements) + " doubles accepted (too large for the dense solvers)");
    }
    off += std::min(step, size - off);
    ++k;
  }
  if (k < 3) fail(path, "malformed variable at byte " + std::to_string(at) + ": no flags, dimensions and name");
}

// matio's own log lines would duplicate our exception messages on stderr.
void silentLog(int, char*) {}

}  // namespace

void checkMatStructure(const std::string& path, std::uintmax_t max_inflated, std::uintmax_t max_elements) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(in)), {});
  if (data.size() < 128) fail(path, "not a MATLAB v5 .mat file: " + std::to_string(data.size()) + " bytes, shorter than its header");
  if (data[126] != 'I' || data[127] != 'M' || data[124] != 0 || data[125] != 1)
    fail(path, "not a little-endian MATLAB v5 .mat file (v7.3/HDF5 and big-endian files are not read; save with "
               "scipy.io.savemat or MATLAB -v7)");
  std::size_t off = 128;
  std::vector<std::uint8_t> inflated;
  while (off < data.size()) {
    if (data.size() - off < 8) fail(path, "truncated: a cut element tag at byte " + std::to_string(off));
    const std::uint32_t type = u32(&data[off]), nbytes = u32(&data[off + 4]);
    if (nbytes > data.size() - off - 8)
      fail(path, "truncated: the element at byte " + std::to_string(off) + " declares " + std::to_string(nbytes) +
                     " bytes, the file has " + std::to_string(data.size() - off - 8) + " more");
    const std::uint8_t* payload = &data[off + 8];
    if (type == kMiMatrix) {
      checkMatrixPayload(path, payload, nbytes, off, max_elements);
    } else if (type == kMiCompressed) {
      z_stream z{};
      if (inflateInit(&z) != Z_OK) fail(path, "zlib cannot start");
      z.next_in = const_cast<Bytef*>(payload);
      z.avail_in = nbytes;
      inflated.clear();
      std::uint8_t chunk[1 << 16];
      int rc = Z_OK;
      while (rc == Z_OK) {
        z.next_out = chunk;
        z.avail_out = sizeof(chunk);
        rc = inflate(&z, Z_NO_FLUSH);
        inflated.insert(inflated.end(), chunk, chunk + (sizeof(chunk) - z.avail_out));
        if (inflated.size() > max_inflated) break;
        if (rc == Z_BUF_ERROR && z.avail_in == 0) break;
      }
      inflateEnd(&z);
      if (inflated.size() > max_inflated)
        fail(path, "the compressed element at byte " + std::to_string(off) + " inflates to more than " +
                       std::to_string(max_inflated) + " bytes");
      if (rc != Z_STREAM_END) fail(path, "the compressed element at byte " + std::to_string(off) + " is corrupt or truncated");
      if (inflated.size() < 8 || u32(inflated.data()) != kMiMatrix ||
          u32(inflated.data() + 4) > inflated.size() - 8)
        fail(path, "the compressed element at byte " + std::to_string(off) + " does not hold one variable");
      checkMatrixPayload(path, inflated.data() + 8, u32(inflated.data() + 4), off, max_elements);
    } else {
      fail(path, "element at byte " + std::to_string(off) + " of type " + std::to_string(type) +
                     ": expected a variable (miMATRIX or miCOMPRESSED)");
    }
    off += 8 + static_cast<std::size_t>(nbytes);
    if (type == kMiMatrix) off = std::min(data.size(), (off + 7) / 8 * 8);
  }
}

MarosMeszarosProblem readMarosMeszaros(const std::string& path, const MatReadLimits& limits, Eigen::Index general_rows) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail(path, "is a folder, expected a .mat file");
  if (!fs::exists(path, ec)) fail(path, "cannot open: no such file");
  if (!fs::is_regular_file(path, ec)) fail(path, "not a regular file (a device or a pipe?), expected a .mat file");
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (ec) fail(path, "cannot open: " + ec.message());
  if (bytes > limits.max_file_bytes)
    fail(path, std::to_string(bytes) + " bytes is larger than the " + std::to_string(limits.max_file_bytes) +
                   " bytes accepted for a .mat QP");
  checkMatStructure(path, 8 * limits.max_dense_doubles + (std::uintmax_t{16} << 20), limits.max_dense_doubles);
  Mat_LogInitFunc("telewalk", &silentLog);
  MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) fail(path, "cannot open as a MATLAB .mat file");
  // Sizes first, from the headers: the dense copies of H (n x n) and A (m x n) together must fit.
  bool found = false;
  const auto [pn, pc] = fieldSize(path, mat.get(), "P", true, limits.max_dense_doubles, &found);
  const auto [am, ac] = fieldSize(path, mat.get(), "A", true, limits.max_dense_doubles, &found);
  const auto nu = static_cast<std::uintmax_t>(std::max(pn, pc)), mu = static_cast<std::uintmax_t>(am);
  if (nu != 0 && (nu > limits.max_dense_doubles / nu || mu > (limits.max_dense_doubles - nu * nu) / nu))
    fail(path, "the QP is too large for the dense solvers: n = " + std::to_string(pn) + ", m = " + std::to_string(am) +
                   " need n*n + m*n = " + std::to_string(nu * nu + mu * nu) + " doubles, more than the " +
                   std::to_string(limits.max_dense_doubles) + " accepted");
  const Eigen::MatrixXd P = readMatrix(path, mat.get(), "P", true, limits.max_dense_doubles);
  if (P.rows() != P.cols()) {
    fail(path, "field P: expected a square matrix, got " + std::to_string(P.rows()) + " x " + std::to_string(P.cols()));
  }
  const Eigen::Index n = P.rows();
  const Eigen::VectorXd q = asVector(path, readMatrix(path, mat.get(), "q", true, limits.max_dense_doubles), "q", n);
  bool has_r = false;
  const Eigen::MatrixXd rm = readMatrix(path, mat.get(), "r", false, limits.max_dense_doubles, &has_r);
  double r = 0.0;
  if (has_r) {
    if (rm.size() != 1) fail(path, "field r: expected a scalar, got " + std::to_string(rm.rows()) + " x " + std::to_string(rm.cols()));
    r = rm(0, 0);
    if (!std::isfinite(r)) fail(path, "field r: expected a finite number, got " + std::to_string(r));
  }
  Eigen::MatrixXd A = readMatrix(path, mat.get(), "A", true, limits.max_dense_doubles);
  if (A.size() == 0) A.resize(0, n);
  if (A.cols() != n) fail(path, "field A: expected " + std::to_string(n) + " columns, got " + std::to_string(A.cols()));
  const Eigen::Index m_all = A.rows();
  const Eigen::VectorXd l = asVector(path, readMatrix(path, mat.get(), "l", true, limits.max_dense_doubles), "l", m_all);
  const Eigen::VectorXd u = asVector(path, readMatrix(path, mat.get(), "u", true, limits.max_dense_doubles), "u", m_all);
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!std::isfinite(q(k))) fail(path, "field q: entry " + std::to_string(k + 1) + " is not finite");
  }
  for (Eigen::Index k = 0; k < m_all; ++k) {
    // +-inf (or |v| >= 1e20) is an absent bound; NaN is no bound at all.
    if (std::isnan(l(k))) fail(path, "field l: entry " + std::to_string(k + 1) + " is NaN (use -1e20 or -inf for no bound)");
    if (std::isnan(u(k))) fail(path, "field u: entry " + std::to_string(k + 1) + " is NaN (use 1e20 or inf for no bound)");
  }
  for (Eigen::Index k = 0; k < P.size(); ++k) {
    if (!std::isfinite(P.data()[k])) fail(path, "field P has a non-finite entry");
  }
  for (Eigen::Index k = 0; k < A.size(); ++k) {
    if (!std::isfinite(A.data()[k])) fail(path, "field A has a non-finite entry");
  }

  MarosMeszarosProblem out;
  out.r = r;
  // Symmetrize P (see header).
  Eigen::MatrixXd H;
  const bool symmetric = P.isApprox(P.transpose(), 0.0) || (P - P.transpose()).cwiseAbs().maxCoeff() == 0.0;
  if (symmetric) {
    H = P;
  } else {
    const bool upper_only = P.triangularView<Eigen::StrictlyLower>().toDenseMatrix().cwiseAbs().maxCoeff() == 0.0;
    const bool lower_only = P.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cwiseAbs().maxCoeff() == 0.0;
    if (upper_only || lower_only) {
      H = P + P.transpose();
      H.diagonal() = P.diagonal();
    } else {
      H = 0.5 * (P + P.transpose());
    }
  }
  if (general_rows < 0 || general_rows > m_all)
    fail(path, "m_general = " + std::to_string(general_rows) + " general rows, but A has " + std::to_string(m_all) + " rows");
  // Split A into general rows and single-nonzero rows (bounds).
  std::vector<Eigen::Index> general;
  Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
  Eigen::VectorXd ub = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < m_all; ++i) {
    Eigen::Index nnz = 0;
    Eigen::Index col = -1;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (A(i, j) != 0.0) {
        ++nnz;
        col = j;
      }
    }
    if (nnz != 1 || i < general_rows) {
      general.push_back(i);
      continue;
    }
    const double c = A(i, col);
    double lo = fromFile(l(i));
    double hi = fromFile(u(i));
    if (c != 1.0) {
      lo /= c;
      hi /= c;
      if (c < 0.0) std::swap(lo, hi);
    }
    lb(col) = std::max(lb(col), lo);
    ub(col) = std::min(ub(col), hi);
    ++out.bound_rows;
  }
  QpProblem& p = out.problem;
  p.resize(n, static_cast<Eigen::Index>(general.size()));
  p.H = H;
  p.g = q;
  p.lb = lb;
  p.ub = ub;
  for (std::size_t k = 0; k < general.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    p.A.row(row) = A.row(general[k]);
    p.lbA(row) = fromFile(l(general[k]));
    p.ubA(row) = fromFile(u(general[k]));
  }
  return out;
}

void writeMarosMeszaros(const std::string& path, const QpProblem& p, double r) {
  const Eigen::Index n = p.numVariables();
  const Eigen::Index m = p.numConstraints();
  std::vector<Eigen::Index> bounded;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!isInfiniteBound(p.lb(j)) || !isInfiniteBound(p.ub(j))) bounded.push_back(j);
  }
  const auto mb = static_cast<Eigen::Index>(bounded.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m + mb, n);
  Eigen::VectorXd l(m + mb), u(m + mb);
  A.topRows(m) = p.A;
  for (Eigen::Index i = 0; i < m; ++i) {
    l(i) = toFile(p.lbA(i));
    u(i) = toFile(p.ubA(i));
  }
  for (Eigen::Index k = 0; k < mb; ++k) {
    const Eigen::Index j = bounded[static_cast<std::size_t>(k)];
    A(m + k, j) = 1.0;
    l(m + k) = toFile(p.lb(j));
    u(m + k) = toFile(p.ub(j));
  }
  Mat_LogInitFunc("telewalk", &silentLog);
  MatPtr mat(Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5));
  if (!mat) fail(path, "cannot create the .mat file");
  writeSparse(path, mat.get(), "P", p.H);
  writeDense(path, mat.get(), "q", p.g);
  writeDense(path, mat.get(), "r", Eigen::VectorXd::Constant(1, r));
  writeSparse(path, mat.get(), "A", A);
  writeDense(path, mat.get(), "l", l);
  writeDense(path, mat.get(), "u", u);
}

}  // namespace telewalk::qp
