#pragma once
// A small streaming JSON writer for the command-line summaries (--json). Non-finite numbers are
// written as null, since JSON has no NaN or infinity.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace telewalk::io {

class JsonWriter {
 public:
  void beginObject();
  void endObject();
  void beginArray();
  void endArray();
  void key(std::string_view k);
  void value(double v);
  void value(long long v);
  void value(long v) { value(static_cast<long long>(v)); }
  void value(int v) { value(static_cast<long long>(v)); }
  void value(std::size_t v) { value(static_cast<long long>(v)); }
  void value(bool v);
  void value(std::string_view v);
  void value(const char* v) { value(std::string_view(v)); }
  void value(const std::string& v) { value(std::string_view(v)); }
  void value(const Eigen::Ref<const Eigen::VectorXd>& v);  ///< as an array
  void null();

  template <typename T>
  void field(std::string_view k, const T& v) {
    key(k);
    value(v);
  }

  const std::string& str() const { return out_; }

 private:
  void separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

/// JSON string escaping (quotes included).
std::string jsonQuote(std::string_view s);

}  // namespace telewalk::io
