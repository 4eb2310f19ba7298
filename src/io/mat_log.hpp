#pragma once
// A run log written as a MATLAB v5 .mat file (libmatio): one variable per signal, a matrix with one
// row per sample. Columns are declared once and preallocated for a maximum number of samples, so
// appending in the control loop neither allocates nor does I/O; write() saves at the end.
// MATLAB's load() and scipy.io.loadmat() read the file.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace telewalk::io {

class MatLog {
 public:
  explicit MatLog(int max_samples) : max_samples_(max_samples) {}

  /// Declares a signal of `width` columns; returns its id. Before the first sample only.
  int addSignal(const std::string& name, int width);
  /// Starts a new sample (row); values not set stay NaN. Returns false when the log is full.
  bool beginSample();
  void set(int signal, const Eigen::Ref<const Eigen::VectorXd>& values);
  void set(int signal, double value);
  int samples() const { return samples_; }
  /// A text variable (a 1 x N char array), e.g. metadata; a second call with the same name replaces it.
  /// Not for the control loop (it allocates).
  void setText(const std::string& name, const std::string& text);

  /// Writes every signal; throws std::runtime_error naming the file on failure.
  void write(const std::filesystem::path& path) const;

 private:
  struct Signal {
    std::string name;
    int width;
    std::vector<double> data;  // row-major samples x width
  };
  int max_samples_;
  int samples_ = 0;
  std::vector<Signal> signals_;
  std::vector<std::pair<std::string, std::string>> texts_;
};

}  // namespace telewalk::io
