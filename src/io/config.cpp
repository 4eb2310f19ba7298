#include "io/config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <toml++/toml.h>

namespace telewalk::io {

namespace {

std::string typeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    default: return "nothing";
  }
}

std::string formatNumber(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

}  // namespace

ConfigError::ConfigError(std::string file, int line, int column, std::string key, std::string message)
    : std::runtime_error([&] {
        std::string where = file;
        if (line > 0) where += fmt::format(":{}:{}", line, column);
        // No file (a command-line option): no empty "file: " in front (": key '...'" read as a bug).
        const std::string prefix = where.empty() ? "" : where + ": ";
        if (key.empty()) return fmt::format("{}{}", prefix, message);
        return fmt::format("{}key '{}': {}", prefix, key, message);
      }()),
      file_(std::move(file)),
      key_(std::move(key)),
      reason_(std::move(message)),
      line_(line),
      column_(column) {}

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::describe() const {
  return fmt::format("in {}{}, {}{}", min_open || std::isinf(min) ? "(" : "[", formatNumber(min), formatNumber(max),
                     max_open || std::isinf(max) ? ")" : "]");
}

// ---------------------------------------------------------------------------------------------
ConfigFile::ConfigFile() = default;
ConfigFile::ConfigFile(ConfigFile&&) noexcept = default;
ConfigFile& ConfigFile::operator=(ConfigFile&&) noexcept = default;
ConfigFile::~ConfigFile() = default;

namespace {
// Empty when `path` is a regular file that can be read, else why not.
std::string fileProblem(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return "is a folder, expected a file";
  if (!std::filesystem::exists(path, ec)) return "no such file";
  if (!std::filesystem::is_regular_file(path, ec)) return "not a regular file (a device or a pipe?)";
  return {};
}
}  // namespace

ConfigFile ConfigFile::load(const std::filesystem::path& path) {
  if (const std::string why = fileProblem(path); !why.empty())
    throw ConfigError(path.string(), 0, 0, "", "cannot open file: " + why);
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (ec) throw ConfigError(path.string(), 0, 0, "", "cannot open file: " + ec.message());
  if (bytes > kMaxFileBytes)
    throw ConfigError(path.string(), 0, 0, "",
                      fmt::format("{} bytes is larger than the {} MiB accepted for a TOML file", bytes, kMaxFileBytes >> 20));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path.string(), 0, 0, "", "cannot open file");
  std::string text(static_cast<std::size_t>(bytes), '\0');
  in.read(text.data(), static_cast<std::streamsize>(bytes));
  text.resize(static_cast<std::size_t>(in.gcount()));
  ConfigFile f = parse(text, path.string());
  f.dir_ = path.parent_path();
  return f;
}

ConfigFile ConfigFile::parse(std::string_view text, const std::string& name) {
  ConfigFile f;
  f.name_ = name;
  f.dir_ = std::filesystem::path(name).parent_path();
  try {
    f.table_ = std::make_unique<toml::table>(toml::parse(text, name));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ConfigError(name, static_cast<int>(b.line), static_cast<int>(b.column), "",
                      fmt::format("TOML syntax error: {}", e.description()));
  }
  return f;
}

ConfigTable ConfigFile::root() const { return ConfigTable(this, table_.get(), ""); }

// ---------------------------------------------------------------------------------------------
const std::string& ConfigTable::fileName() const { return file_->fileName(); }

std::string ConfigTable::keyPath(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  return fmt::format("{}.{}", path_, key);
}

bool ConfigTable::has(std::string_view key) const { return table_->get(key) != nullptr; }

bool ConfigTable::hasTable(std::string_view key) const {
  const toml::node* node = table_->get(key);
  return node != nullptr && node->is_table();
}

std::vector<std::string> ConfigTable::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : *table_) out.emplace_back(k.str());
  return out;
}

int ConfigTable::lineOf(std::string_view key) const {
  const toml::node* n = table_->get(key);
  return n ? static_cast<int>(n->source().begin.line) : 0;
}

void ConfigTable::failAt(const toml::node* node, std::string_view key, const std::string& message) const {
  const toml::source_region& src = node ? node->source() : table_->source();
  throw ConfigError(fileName(), static_cast<int>(src.begin.line), static_cast<int>(src.begin.column),
                    keyPath(key), message);
}

void ConfigTable::fail(std::string_view key, const std::string& message) const {
  failAt(table_->get(key), key, message);
}

const toml::node& ConfigTable::require(std::string_view key) const {
  const toml::node* n = table_->get(key);
  if (!n) failAt(nullptr, key, "missing (required)");
  return *n;
}

double ConfigTable::checkedDouble(const toml::node& node, std::string_view key, Range range) const {
  double v = 0;
  if (auto f = node.value_exact<double>()) {
    v = *f;
  } else if (auto i = node.value_exact<int64_t>()) {
    v = static_cast<double>(*i);
  } else {
    failAt(&node, key, fmt::format("expected a number, got {}", typeName(node)));
  }
  // Every number of a configuration is finite, whatever its range: an open-ended range ((0, inf)) says
  // "no upper bound", not "infinity is a gain" (`com_kp = inf` crashed the QP on its first cycle). No
  // key read through ConfigTable gives infinity a meaning; the one that does, a solver's time_limit_s
  // ("inf = none"), is read by the solver's own settings reader.
  if (!std::isfinite(v))
    failAt(&node, key, fmt::format("expected a finite number {}, got {}", range.describe(), formatNumber(v)));
  if (!range.contains(v))
    failAt(&node, key, fmt::format("expected a value {}, got {}", range.describe(), formatNumber(v)));
  return v;
}

double ConfigTable::getDouble(std::string_view key, Range range) const {
  return checkedDouble(require(key), key, range);
}

double ConfigTable::getDouble(std::string_view key, double fallback, Range range) const {
  if (!has(key)) return fallback;
  return getDouble(key, range);
}

std::int64_t ConfigTable::getInt(std::string_view key, Range range) const {
  const toml::node& n = require(key);
  auto i = n.value_exact<int64_t>();
  if (!i) failAt(&n, key, fmt::format("expected an integer, got {}", typeName(n)));
  if (!range.contains(static_cast<double>(*i)))
    failAt(&n, key, fmt::format("expected an integer {}, got {}", range.describe(), *i));
  return *i;
}

std::int64_t ConfigTable::getInt(std::string_view key, std::int64_t fallback, Range range) const {
  if (!has(key)) return fallback;
  return getInt(key, range);
}

bool ConfigTable::getBool(std::string_view key) const {
  const toml::node& n = require(key);
  auto b = n.value_exact<bool>();
  if (!b) failAt(&n, key, fmt::format("expected a boolean, got {}", typeName(n)));
  return *b;
}

bool ConfigTable::getBool(std::string_view key, bool fallback) const {
  return has(key) ? getBool(key) : fallback;
}

std::string ConfigTable::getString(std::string_view key) const {
  const toml::node& n = require(key);
  auto s = n.value_exact<std::string>();
  if (!s) failAt(&n, key, fmt::format("expected a string, got {}", typeName(n)));
  return *s;
}

std::string ConfigTable::getString(std::string_view key, std::string fallback) const {
  return has(key) ? getString(key) : fallback;
}

std::string ConfigTable::getChoice(std::string_view key, std::initializer_list<std::string_view> allowed) const {
  std::string v = getString(key);
  for (auto a : allowed)
    if (a == v) return v;
  std::string list;
  for (auto a : allowed) list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", a);
  fail(key, fmt::format("expected one of {}, got \"{}\"", list, v));
}

std::string ConfigTable::getChoice(std::string_view key, std::string fallback,
                                   std::initializer_list<std::string_view> allowed) const {
  return has(key) ? getChoice(key, allowed) : fallback;
}

std::vector<double> ConfigTable::getDoubleArray(std::string_view key, int size, Range range) const {
  const toml::node& n = require(key);
  const toml::array* arr = n.as_array();
  if (!arr) failAt(&n, key, fmt::format("expected an array of numbers, got {}", typeName(n)));
  if (size >= 0 && static_cast<int>(arr->size()) != size)
    failAt(&n, key, fmt::format("expected {} numbers, got {}", size, arr->size()));
  std::vector<double> out;
  out.reserve(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i)
    out.push_back(checkedDouble(*arr->get(i), fmt::format("{}[{}]", key, i), range));
  return out;
}

std::vector<std::string> ConfigTable::getStringArray(std::string_view key) const {
  const toml::node& n = require(key);
  const toml::array* arr = n.as_array();
  if (!arr) failAt(&n, key, fmt::format("expected an array of strings, got {}", typeName(n)));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    auto s = e.value_exact<std::string>();
    if (!s) failAt(&e, fmt::format("{}[{}]", key, i), fmt::format("expected a string, got {}", typeName(e)));
    out.push_back(*s);
  }
  return out;
}

std::filesystem::path ConfigTable::getPath(std::string_view key) const {
  std::filesystem::path p = getString(key);
  if (p.is_relative()) p = file_->directory() / p;
  return p.lexically_normal();
}

std::filesystem::path ConfigTable::getFilePath(std::string_view key) const {
  const std::filesystem::path p = getPath(key);
  if (const std::string why = fileProblem(p); !why.empty()) fail(key, fmt::format("'{}': {}", p.string(), why));
  return p;
}

ConfigTable ConfigTable::table(std::string_view key) const {
  const toml::node& n = require(key);
  const toml::table* t = n.as_table();
  if (!t) failAt(&n, key, fmt::format("expected a table, got {}", typeName(n)));
  return ConfigTable(file_, t, keyPath(key));
}

std::optional<ConfigTable> ConfigTable::optionalTable(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return table(key);
}

void ConfigTable::rejectUnknownKeys(std::initializer_list<std::string_view> known) const {
  for (const auto& [k, v] : *table_) {
    bool ok = false;
    for (auto kn : known) ok = ok || (kn == k.str());
    if (!ok) {
      std::string list;
      for (auto kn : known) list += fmt::format("{}{}", list.empty() ? "" : ", ", kn);
      failAt(&v, k.str(), fmt::format("unknown key (expected one of: {})", list));
    }
  }
}

void ConfigTable::rejectUnknownKeys(const std::vector<std::string>& known) const {
  for (const auto& [k, v] : *table_) {
    bool ok = false;
    for (const auto& kn : known) ok = ok || (kn == k.str());
    if (!ok) failAt(&v, k.str(), "unknown key");
  }
}

}  // namespace telewalk::io
