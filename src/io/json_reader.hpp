#pragma once
// A small JSON reader for the project's own summaries (the `--json` output of a child `telewalk`
// process, the campaign's result files): the document flattened to dotted paths, arrays indexed
// ("walk.qp_solve_time_us.p50", "pushes_applied[0].time_s"). Not a general-purpose library: numbers
// are doubles, nesting is bounded, and a malformed document is a JsonParseError with its offset.
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace telewalk::io {

class JsonParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JsonScalar {
  enum class Type { Null, Bool, Number, String } type = Type::Null;
  double number = 0;
  bool boolean = false;
  std::string string;
};

class FlatJson {
 public:
  /// Parses one JSON value (usually an object); throws JsonParseError.
  static FlatJson parse(std::string_view text);

  bool has(const std::string& path) const { return values_.count(path) > 0; }
  std::optional<double> number(const std::string& path) const;
  double number(const std::string& path, double fallback) const;
  std::optional<bool> boolean(const std::string& path) const;
  std::string string(const std::string& path, const std::string& fallback = {}) const;
  /// Number of elements of the array at `path` (0 when absent or not an array).
  int arraySize(const std::string& path) const;
  const std::map<std::string, JsonScalar>& values() const { return values_; }

 private:
  std::map<std::string, JsonScalar> values_;
  std::map<std::string, int> array_sizes_;
  friend class JsonFlattener;
};

}  // namespace telewalk::io
