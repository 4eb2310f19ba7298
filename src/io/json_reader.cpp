#include "io/json_reader.hpp"

#include <cstdlib>
#include <string>

namespace telewalk::io {

class JsonFlattener {
 public:
  JsonFlattener(std::string_view text, FlatJson& out) : s_(text), out_(out) {}

  void document() {
    value("", 0);
    skipSpace();
    if (i_ != s_.size()) fail("trailing characters");
  }

 private:
  static constexpr int kMaxDepth = 64;  // our summaries nest three or four levels

  [[noreturn]] void fail(const std::string& what) const {
    throw JsonParseError("JSON: " + what + " at offset " + std::to_string(i_));
  }
  void skipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  bool consume(char c) {
    skipSpace();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!consume(c)) fail(std::string("expected '") + c + "'");
  }
  bool literal(std::string_view word) {
    if (s_.substr(i_, word.size()) == word) {
      i_ += word.size();
      return true;
    }
    return false;
  }

  std::string string() {
    expect('"');
    std::string r;
    while (true) {
      if (i_ >= s_.size()) fail("unterminated string");
      const char c = s_[i_++];
      if (c == '"') return r;
      if (c != '\\') {
        r += c;
        continue;
      }
      if (i_ >= s_.size()) fail("unterminated escape");
      const char e = s_[i_++];
      switch (e) {
        case 'n': r += '\n'; break;
        case 't': r += '\t'; break;
        case 'r': r += '\r'; break;
        case 'b': r += '\b'; break;
        case 'f': r += '\f'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          const unsigned long cp = std::strtoul(std::string(s_.substr(i_, 4)).c_str(), nullptr, 16);
          i_ += 4;
          // UTF-8 of the basic plane (our writer escapes control characters only).
          if (cp < 0x80) {
            r += static_cast<char>(cp);
          } else if (cp < 0x800) {
            r += static_cast<char>(0xC0 | (cp >> 6));
            r += static_cast<char>(0x80 | (cp & 0x3F));
          } else {
            r += static_cast<char>(0xE0 | (cp >> 12));
            r += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            r += static_cast<char>(0x80 | (cp & 0x3F));
          }
          break;
        }
        default: r += e;  // \" \\ \/
      }
    }
  }

  void value(const std::string& path, int depth) {
    if (depth > kMaxDepth) fail("nested too deeply");
    skipSpace();
    if (i_ >= s_.size()) fail("unexpected end");
    JsonScalar v;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      if (consume('}')) return;
      do {
        skipSpace();
        const std::string k = string();
        expect(':');
        value(path.empty() ? k : path + "." + k, depth + 1);
      } while (consume(','));
      expect('}');
      return;
    }
    if (c == '[') {
      ++i_;
      int n = 0;
      if (!consume(']')) {
        do {
          value(path + "[" + std::to_string(n++) + "]", depth + 1);
        } while (consume(','));
        expect(']');
      }
      out_.array_sizes_[path] = n;
      return;
    }
    if (c == '"') {
      v.type = JsonScalar::Type::String;
      v.string = string();
    } else if (literal("true")) {
      v.type = JsonScalar::Type::Bool;
      v.boolean = true;
    } else if (literal("false")) {
      v.type = JsonScalar::Type::Bool;
    } else if (literal("null")) {
      v.type = JsonScalar::Type::Null;
    } else {
      const std::string rest(s_.substr(i_, 64));
      char* end = nullptr;
      v.number = std::strtod(rest.c_str(), &end);
      if (end == rest.c_str()) fail("expected a value");
      v.type = JsonScalar::Type::Number;
      i_ += static_cast<std::size_t>(end - rest.c_str());
    }
    out_.values_[path] = std::move(v);
  }

  std::string_view s_;
  std::size_t i_ = 0;
  FlatJson& out_;
};

FlatJson FlatJson::parse(std::string_view text) {
  FlatJson f;
  JsonFlattener(text, f).document();
  return f;
}

std::optional<double> FlatJson::number(const std::string& path) const {
  const auto it = values_.find(path);
  if (it == values_.end() || it->second.type != JsonScalar::Type::Number) return std::nullopt;
  return it->second.number;
}

double FlatJson::number(const std::string& path, double fallback) const { return number(path).value_or(fallback); }

std::optional<bool> FlatJson::boolean(const std::string& path) const {
  const auto it = values_.find(path);
  if (it == values_.end() || it->second.type != JsonScalar::Type::Bool) return std::nullopt;
  return it->second.boolean;
}

std::string FlatJson::string(const std::string& path, const std::string& fallback) const {
  const auto it = values_.find(path);
  if (it == values_.end() || it->second.type != JsonScalar::Type::String) return fallback;
  return it->second.string;
}

int FlatJson::arraySize(const std::string& path) const {
  const auto it = array_sizes_.find(path);
  return it == array_sizes_.end() ? 0 : it->second;
}

}  // namespace telewalk::io
