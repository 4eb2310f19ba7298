#include "solvers/nlp/nlp_recording.hpp"

#include "solvers/nlp/problem_families.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace telewalk::nlp {

namespace {

constexpr const char* kMagic = "telewalk-nlp-record";
constexpr long kMaxCount = 10'000'000;

std::string number17(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

template <class Vector>
void writeNumbers(std::ostream& out, const char* key, const Vector& v, Eigen::Index size) {
  out << key << ' ' << size << '\n';
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!std::isfinite(v[static_cast<std::size_t>(i)]))
      throw std::invalid_argument(std::string("writeNlpRecord: ") + key + " entry " + std::to_string(i) + " is not finite");
    out << number17(v[static_cast<std::size_t>(i)]) << ((i + 1) % 8 == 0 || i + 1 == size ? '\n' : ' ');
  }
}

// Whitespace-separated tokens with the line each came from.
class Tokens {
 public:
  Tokens(const std::string& file, std::istream& in) : file_(file) {
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::istringstream words(line);
      std::string word;
      while (words >> word) tokens_.push_back({word, number});
    }
    last_line_ = number;
  }
  [[noreturn]] void fail(const std::string& why) const {
    const int line = next_ < tokens_.size() ? tokens_[next_].line : last_line_;
    throw std::runtime_error(file_ + ":" + std::to_string(line) + ": " + why);
  }
  const std::string& word(const char* what) {
    if (next_ >= tokens_.size()) fail(std::string("unexpected end of file, expected ") + what);
    return tokens_[next_++].text;
  }
  void expect(const char* key) {
    const std::string& w = word(key);
    if (w != key) {
      --next_;
      fail(std::string("expected \"") + key + "\", got \"" + w + "\"");
    }
  }
  double number(const char* what) {
    const std::string& w = word(what);
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || !std::isfinite(v)) {
      --next_;
      fail(std::string(what) + ": expected a finite number, got \"" + w + "\"");
    }
    return v;
  }
  long count(const char* key) {
    expect(key);
    const double v = number(key);
    if (v < 0 || v > kMaxCount || std::floor(v) != v) {
      --next_;
      fail(std::string(key) + ": expected a count in [0, " + std::to_string(kMaxCount) + "]");
    }
    return static_cast<long>(v);
  }
  bool done() const { return next_ >= tokens_.size(); }

 private:
  struct Token {
    std::string text;
    int line;
  };
  std::string file_;
  std::vector<Token> tokens_;
  std::size_t next_ = 0;
  int last_line_ = 0;
};

Eigen::VectorXd readVector(Tokens& t, const char* key) {
  const long size = t.count(key);
  Eigen::VectorXd v(size);
  for (long i = 0; i < size; ++i) v(i) = t.number(key);
  return v;
}

}  // namespace

std::string writeNlpRecord(const std::string& dir, const NlpRecord& r) {
  if (r.family.empty() || r.family.find_first_of(" \t\r\n") != std::string::npos)
    throw std::invalid_argument("writeNlpRecord: family \"" + r.family + "\" is empty or has white space");
  if (!std::isfinite(r.time_s)) throw std::invalid_argument("writeNlpRecord: time_s is not finite");
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  char name[32];
  std::snprintf(name, sizeof(name), "nlp_%06ld.nlp", r.seq);
  const std::string path = (fs::path(dir) / name).string();
  std::ostringstream out;
  out << kMagic << ' ' << kNlpRecordVersion << '\n'
      << "family " << r.family << '\n'
      << "seq " << r.seq << '\n'
      << "time_s " << number17(r.time_s) << '\n';
  writeNumbers(out, "parameters", r.parameters, static_cast<Eigen::Index>(r.parameters.size()));
  writeNumbers(out, "x0", r.x0, r.x0.size());
  writeNumbers(out, "y_g0", r.y_g0, r.y_g0.size());
  writeNumbers(out, "y_x0", r.y_x0, r.y_x0.size());
  out << "end\n";
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << out.str();
  file.close();
  if (!file) throw std::runtime_error(path + ": cannot write");
  return path;
}

NlpRecord readNlpRecord(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Tokens t(path, in);
  t.expect(kMagic);
  const double version = t.number("version");
  if (version != kNlpRecordVersion)
    t.fail("version " + number17(version) + " (this reader knows version " + std::to_string(kNlpRecordVersion) + ")");
  NlpRecord r;
  r.file = path;
  t.expect("family");
  r.family = t.word("a family name");
  t.expect("seq");
  const double seq = t.number("seq");
  if (std::floor(seq) != seq || std::abs(seq) > 1e15) t.fail("seq: expected an integer");
  r.seq = static_cast<long>(seq);
  t.expect("time_s");
  r.time_s = t.number("time_s");
  const Eigen::VectorXd parameters = readVector(t, "parameters");
  r.parameters.assign(parameters.data(), parameters.data() + parameters.size());
  r.x0 = readVector(t, "x0");
  r.y_g0 = readVector(t, "y_g0");
  r.y_x0 = readVector(t, "y_x0");
  t.expect("end");
  if (!t.done()) t.fail("text after \"end\"");
  return r;
}

std::unique_ptr<NlpProblem> makeRecordedProblem(const NlpRecord& r) {
  std::unique_ptr<NlpProblem> problem;
  try {
    problem = makeFamilyProblem(r.family, r.parameters);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(r.file + ": " + e.what());
  }
  const NlpDimensions d = problem->dimensions();
  const auto check = [&](const char* what, Eigen::Index size, int expected, bool optional) {
    if (size != expected && !(optional && size == 0))
      throw std::runtime_error(r.file + ": " + what + " has " + std::to_string(size) + " entries, the " + r.family +
                               " problem " + std::to_string(expected) + (optional ? " (or 0)" : ""));
  };
  check("x0", r.x0.size(), d.variables, false);
  check("y_g0", r.y_g0.size(), d.constraints, true);
  check("y_x0", r.y_x0.size(), d.variables, true);
  return problem;
}

std::vector<std::string> listNlpRecords(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() && entry.path().extension() == ".nlp") files.push_back(entry.path().string());
  if (ec) throw std::runtime_error(dir + ": " + ec.message());
  if (files.empty()) throw std::runtime_error(dir + ": no .nlp records");
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace telewalk::nlp
