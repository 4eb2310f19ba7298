#include "io/json_writer.hpp"

#include <fmt/format.h>

#include <cmath>

namespace telewalk::io {

std::string jsonQuote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        else
          out += c;
    }
  }
  return out + "\"";
}

void JsonWriter::separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.empty()) {
    if (!first_.back()) out_ += ",";
    first_.back() = false;
  }
}

void JsonWriter::beginObject() {
  separate();
  out_ += "{";
  first_.push_back(true);
}
void JsonWriter::endObject() {
  out_ += "}";
  first_.pop_back();
}
void JsonWriter::beginArray() {
  separate();
  out_ += "[";
  first_.push_back(true);
}
void JsonWriter::endArray() {
  out_ += "]";
  first_.pop_back();
}
void JsonWriter::key(std::string_view k) {
  separate();
  out_ += jsonQuote(k);
  out_ += ":";
  after_key_ = true;
}
void JsonWriter::value(double v) {
  separate();
  out_ += std::isfinite(v) ? fmt::format("{}", v) : "null";
}
void JsonWriter::value(long long v) {
  separate();
  out_ += fmt::format("{}", v);
}
void JsonWriter::value(bool v) {
  separate();
  out_ += v ? "true" : "false";
}
void JsonWriter::value(std::string_view v) {
  separate();
  out_ += jsonQuote(v);
}
void JsonWriter::value(const Eigen::Ref<const Eigen::VectorXd>& v) {
  beginArray();
  for (Eigen::Index i = 0; i < v.size(); ++i) value(v[i]);
  endArray();
}
void JsonWriter::null() {
  separate();
  out_ += "null";
}

}  // namespace telewalk::io
