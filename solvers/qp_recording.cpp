#include "solvers/qp_recording.hpp"

#include <matio.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "solvers/maros_meszaros.hpp"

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

void silentLog(int, char*) {}

void writeVector(const std::string& path, mat_t* mat, const char* name, const Eigen::VectorXd& v) {
  Eigen::VectorXd copy = v;
  size_t dims[2] = {static_cast<size_t>(v.size()), 1};
  VarPtr var(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, copy.data(), MAT_F_DONT_COPY_DATA));
  if (!var || Mat_VarWrite(mat, var.get(), MAT_COMPRESSION_NONE) != 0)
    throw std::runtime_error(path + ": cannot write " + name);
}

void writeScalar(const std::string& path, mat_t* mat, const char* name, double v) {
  writeVector(path, mat, name, Eigen::VectorXd::Constant(1, v));
}

// Reads an optional real dense double variable; empty if absent or of another class.
Eigen::VectorXd readOptional(mat_t* mat, const char* name, bool& present) {
  VarPtr var(Mat_VarRead(mat, name));
  present = false;
  if (!var || var->class_type != MAT_C_DOUBLE || var->data_type != MAT_T_DOUBLE || var->isComplex || var->rank != 2)
    return {};
  const Eigen::Index size = static_cast<Eigen::Index>(var->dims[0] * var->dims[1]);
  present = true;
  if (size == 0) return Eigen::VectorXd(0);
  return Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(var->data), size);
}

std::string fmt17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

QpStatus statusFromCode(int code) {
  if (code < 0 || code > static_cast<int>(QpStatus::NotSolved)) return QpStatus::NotSolved;
  return static_cast<QpStatus>(code);
}

QpRecorder::QpRecorder(std::size_t capacity, Eigen::Index n, Eigen::Index m) : slots_(capacity), n_(n), m_(m) {
  for (auto& s : slots_) {
    s.problem.resize(n, m);  // zero-filled: the pages are touched here, not in the loop
    s.x = Eigen::VectorXd::Zero(n);
    s.y_A = Eigen::VectorXd::Zero(m);
    s.y_bounds = Eigen::VectorXd::Zero(n);
  }
}

bool QpRecorder::record(double time_s, const QpProblem& p, const QpResult& r) {
  if (used_ >= slots_.size() || p.numVariables() != n_ || p.numConstraints() != m_ || r.x.size() != n_ ||
      r.y_A.size() != m_ || r.y_bounds.size() != n_) {
    ++dropped_;
    return false;
  }
  RecordedQp& s = slots_[used_];
  s.seq = static_cast<long>(used_);
  s.time_s = time_s;
  s.problem.H = p.H;  // same sizes: plain copies, no allocation
  s.problem.g = p.g;
  s.problem.A = p.A;
  s.problem.lbA = p.lbA;
  s.problem.ubA = p.ubA;
  s.problem.lb = p.lb;
  s.problem.ub = p.ub;
  s.x = r.x;
  s.y_A = r.y_A;
  s.y_bounds = r.y_bounds;
  s.has_solution = true;
  s.status = r.status;
  s.iterations = r.iterations;
  s.solve_time_s = r.solve_time_s;
  s.objective = r.objective;
  ++used_;
  return true;
}

void QpRecorder::write(const std::string& dir, const std::string& solver) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": cannot create the folder");
  const std::string index_path = (fs::path(dir) / "index.csv").string();
  std::ofstream index(index_path);
  if (!index) throw std::runtime_error(index_path + ": cannot write");
  index << "seq,time_s,file,status,iterations,solve_time_s,objective,n,m,solver\n";
  Mat_LogInitFunc("telewalk", &silentLog);
  for (std::size_t k = 0; k < used_; ++k) {
    const RecordedQp& s = slots_[k];
    char name[32];
    std::snprintf(name, sizeof name, "qp_%06ld.mat", s.seq);
    const std::string path = (fs::path(dir) / name).string();
    writeMarosMeszaros(path, s.problem);
    {
      MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDWR));
      if (!mat) throw std::runtime_error(path + ": cannot reopen to append the solution");
      writeVector(path, mat.get(), "x", s.x);
      writeVector(path, mat.get(), "y_A", s.y_A);
      writeVector(path, mat.get(), "y_bounds", s.y_bounds);
      writeScalar(path, mat.get(), "m_general", static_cast<double>(m_));
      writeScalar(path, mat.get(), "seq", static_cast<double>(s.seq));
      writeScalar(path, mat.get(), "time_s", s.time_s);
      writeScalar(path, mat.get(), "status", static_cast<double>(static_cast<int>(s.status)));
      writeScalar(path, mat.get(), "iterations", static_cast<double>(s.iterations));
      writeScalar(path, mat.get(), "solve_time_s", s.solve_time_s);
      writeScalar(path, mat.get(), "objective", s.objective);
    }
    index << s.seq << ',' << fmt17(s.time_s) << ',' << name << ',' << toString(s.status) << ',' << s.iterations << ','
          << fmt17(s.solve_time_s) << ',' << fmt17(s.objective) << ',' << n_ << ',' << m_ << ',' << solver << '\n';
  }
  if (!index) throw std::runtime_error(index_path + ": write failed");
}

RecordedQp readQpFile(const std::string& path) {
  RecordedQp out;
  // The checks and the size limits come first (readMarosMeszaros throws on a bad file); m_general is
  // read only from a file that passed them.
  MarosMeszarosProblem mm = readMarosMeszaros(path);
  Mat_LogInitFunc("telewalk", &silentLog);
  MatPtr mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw std::runtime_error(path + ": cannot open as a MATLAB .mat file");
  bool has_x = false, has_yA = false, has_yb = false, present = false;
  auto scalar = [&](const char* name, double fallback) {
    const Eigen::VectorXd v = readOptional(mat.get(), name, present);
    return present && v.size() == 1 ? v(0) : fallback;
  };
  out.recorded_general_rows = static_cast<Eigen::Index>(scalar("m_general", -1));
  // A recorded general row with one nonzero (the DCM MPC's ZMP row of a support-polygon edge parallel
  // to an axis) is read back as the row it was, not as a bound, so the replay solves what the
  // controller solved.
  if (out.recorded_general_rows > mm.problem.numConstraints()) mm = readMarosMeszaros(path, {}, out.recorded_general_rows);
  out.problem = std::move(mm.problem);
  out.file = path;
  Eigen::VectorXd x = readOptional(mat.get(), "x", has_x);
  Eigen::VectorXd yA = readOptional(mat.get(), "y_A", has_yA);
  Eigen::VectorXd yb = readOptional(mat.get(), "y_bounds", has_yb);
  if (has_x && has_yA && has_yb && x.size() == out.problem.numVariables() && yb.size() == x.size() &&
      yA.size() == out.problem.numConstraints()) {
    out.x = std::move(x);
    out.y_A = std::move(yA);
    out.y_bounds = std::move(yb);
    out.has_solution = true;
  }
  out.seq = static_cast<long>(scalar("seq", 0));
  out.time_s = scalar("time_s", 0);
  out.status = statusFromCode(static_cast<int>(scalar("status", static_cast<double>(static_cast<int>(QpStatus::NotSolved)))));
  out.iterations = static_cast<int>(scalar("iterations", -1));
  out.solve_time_s = scalar("solve_time_s", -1);
  out.objective = scalar("objective", out.has_solution ? out.problem.objective(out.x) : 0.0);
  return out;
}

std::vector<std::string> listQpFiles(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": not a folder");
  std::vector<std::string> files;
  const fs::path index_path = fs::path(dir) / "index.csv";
  if (fs::exists(index_path, ec)) {
    std::ifstream in(index_path);
    std::string line;
    std::getline(in, line);  // header
    int file_col = -1, col = 0;
    {
      std::stringstream hs(line);
      std::string name;
      while (std::getline(hs, name, ',')) {
        if (name == "file") file_col = col;
        ++col;
      }
    }
    if (file_col < 0) throw std::runtime_error(index_path.string() + ": no \"file\" column in the header");
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      std::stringstream ls(line);
      std::string cell;
      for (int c = 0; c <= file_col && std::getline(ls, cell, ','); ++c) {
      }
      files.push_back((fs::path(dir) / cell).string());
    }
  } else {
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".mat") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
  }
  if (files.empty()) throw std::runtime_error(dir + ": no .mat files");
  return files;
}

}  // namespace telewalk::qp
