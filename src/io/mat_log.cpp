#include "io/mat_log.hpp"

#include <fmt/format.h>
#include <matio.h>

#include <limits>
#include <stdexcept>

namespace telewalk::io {

int MatLog::addSignal(const std::string& name, int width) {
  if (samples_ > 0) throw std::logic_error("MatLog: signals must be declared before the first sample");
  signals_.push_back({name, width, std::vector<double>(static_cast<std::size_t>(max_samples_) * width,
                                                        std::numeric_limits<double>::quiet_NaN())});
  return static_cast<int>(signals_.size()) - 1;
}

bool MatLog::beginSample() {
  if (samples_ >= max_samples_) return false;
  ++samples_;
  return true;
}

void MatLog::set(int signal, const Eigen::Ref<const Eigen::VectorXd>& values) {
  Signal& s = signals_[signal];
  if (samples_ == 0 || values.size() != s.width) return;
  std::copy(values.data(), values.data() + s.width, s.data.begin() + static_cast<std::ptrdiff_t>(samples_ - 1) * s.width);
}

void MatLog::set(int signal, double value) {
  Signal& s = signals_[signal];
  if (samples_ == 0 || s.width != 1) return;
  s.data[static_cast<std::size_t>(samples_ - 1)] = value;
}

void MatLog::setText(const std::string& name, const std::string& text) {
  for (auto& [n, t] : texts_) {
    if (n == name) {
      t = text;
      return;
    }
  }
  texts_.emplace_back(name, text);
}

void MatLog::write(const std::filesystem::path& path) const {
  mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, MAT_FT_MAT5);
  if (!mat) throw std::runtime_error(fmt::format("{}: cannot create .mat file", path.string()));
  for (const Signal& s : signals_) {
    // MATLAB stores column-major: transpose the row-major samples x width block.
    std::vector<double> col(static_cast<std::size_t>(samples_) * s.width);
    for (int r = 0; r < samples_; ++r)
      for (int c = 0; c < s.width; ++c)
        col[static_cast<std::size_t>(c) * samples_ + r] = s.data[static_cast<std::size_t>(r) * s.width + c];
    size_t dims[2] = {static_cast<size_t>(samples_), static_cast<size_t>(s.width)};
    matvar_t* var = Mat_VarCreate(s.name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, col.data(), 0);
    const int rc = var ? Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE) : -1;
    if (var) Mat_VarFree(var);
    if (rc != 0) {
      Mat_Close(mat);
      throw std::runtime_error(fmt::format("{}: cannot write variable '{}'", path.string(), s.name));
    }
  }
  for (const auto& [name, text] : texts_) {
    size_t dims[2] = {1, text.size()};
    std::string copy = text;  // matio takes a non-const pointer
    matvar_t* var = Mat_VarCreate(name.c_str(), MAT_C_CHAR, MAT_T_UINT8, 2, dims, copy.data(), 0);
    const int rc = var ? Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE) : -1;
    if (var) Mat_VarFree(var);
    if (rc != 0) {
      Mat_Close(mat);
      throw std::runtime_error(fmt::format("{}: cannot write variable '{}'", path.string(), name));
    }
  }
  Mat_Close(mat);
}

}  // namespace telewalk::io
