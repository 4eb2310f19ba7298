#pragma once
// TOML configuration with validation at load. Every value a user tunes is read through ConfigTable,
// which checks its type and range and, when either is wrong, throws ConfigError naming the file,
// the line and column of the key, the dotted key and what was expected. Unknown keys are errors too
// (a misspelt gain must not silently fall back to a default). Numbers must be finite whatever the
// range (inf and nan are refused at their key): an open-ended range has no upper bound, nothing more.
//
// Units are SI (metres, seconds, radians) unless the key name says otherwise (`_deg`, `_ms`).
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace telewalk::io {

/// A configuration error: "file:line:column: key 'a.b': message".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, int column, std::string key, std::string message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }      ///< 0 when unknown
  int column() const { return column_; }  ///< 0 when unknown
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, key_, reason_;
  int line_, column_;
};

/// Closed or open interval for a numeric value.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;

  bool contains(double v) const;
  std::string describe() const;  ///< e.g. "in (0, inf)"

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range nonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range atLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range between(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
};

class ConfigFile;

/// A view of one TOML table of a loaded file. Cheap to copy; valid while its ConfigFile lives.
class ConfigTable {
 public:
  bool has(std::string_view key) const;
  /// True when `key` is present and is a table (a [section] or an inline { ... }).
  bool hasTable(std::string_view key) const;
  /// Keys present in this table, in file order.
  std::vector<std::string> keys() const;

  double getDouble(std::string_view key, Range range = Range::any()) const;
  double getDouble(std::string_view key, double fallback, Range range) const;  ///< fallback if absent
  std::int64_t getInt(std::string_view key, Range range = Range::any()) const;
  std::int64_t getInt(std::string_view key, std::int64_t fallback, Range range) const;
  bool getBool(std::string_view key) const;
  bool getBool(std::string_view key, bool fallback) const;
  std::string getString(std::string_view key) const;
  std::string getString(std::string_view key, std::string fallback) const;
  /// One of `allowed`; the error lists them.
  std::string getChoice(std::string_view key, std::initializer_list<std::string_view> allowed) const;
  std::string getChoice(std::string_view key, std::string fallback,
                        std::initializer_list<std::string_view> allowed) const;
  /// Array of numbers; `size` < 0 accepts any length.
  std::vector<double> getDoubleArray(std::string_view key, int size = -1, Range range = Range::any()) const;
  std::vector<std::string> getStringArray(std::string_view key) const;
  /// A path value, resolved relative to the directory of the file it was read from.
  std::filesystem::path getPath(std::string_view key) const;
  /// As getPath, and the path must name an existing regular file (not a folder or a device): else a
  /// ConfigError at the key.
  std::filesystem::path getFilePath(std::string_view key) const;

  ConfigTable table(std::string_view key) const;                  ///< required sub-table
  std::optional<ConfigTable> optionalTable(std::string_view key) const;

  /// Throws ConfigError for the first key not in `known`.
  void rejectUnknownKeys(std::initializer_list<std::string_view> known) const;
  void rejectUnknownKeys(const std::vector<std::string>& known) const;

  /// Throws ConfigError located at `key` (or at the table itself when the key is absent).
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

  /// Dotted path of this table ("" for the root) and of a key inside it.
  const std::string& path() const { return path_; }
  std::string keyPath(std::string_view key) const;
  const std::string& fileName() const;

  /// Raw access for code that converts a whole table (e.g. solver settings).
  const toml::table& raw() const { return *table_; }
  /// Line of a key (0 if unknown).
  int lineOf(std::string_view key) const;

 private:
  friend class ConfigFile;
  ConfigTable(const ConfigFile* file, const toml::table* table, std::string path)
      : file_(file), table_(table), path_(std::move(path)) {}
  const toml::node& require(std::string_view key) const;
  [[noreturn]] void failAt(const toml::node* node, std::string_view key, const std::string& message) const;
  double checkedDouble(const toml::node& node, std::string_view key, Range range) const;

  const ConfigFile* file_;
  const toml::table* table_;
  std::string path_;
};

/// A parsed TOML file. A syntax error throws ConfigError with the parser's line and column.
class ConfigFile {
 public:
  static constexpr std::uintmax_t kMaxFileBytes = 16u << 20;  ///< configurations are a few KiB
  /// Reads a regular file of at most kMaxFileBytes (a folder, a device or a larger file is a ConfigError).
  static ConfigFile load(const std::filesystem::path& path);
  /// Parse text as if read from `name` (tests, embedded defaults).
  static ConfigFile parse(std::string_view text, const std::string& name);

  ConfigFile(ConfigFile&&) noexcept;
  ConfigFile& operator=(ConfigFile&&) noexcept;
  ~ConfigFile();

  ConfigTable root() const;
  const std::string& fileName() const { return name_; }
  const std::filesystem::path& directory() const { return dir_; }

 private:
  ConfigFile();
  std::unique_ptr<toml::table> table_;
  std::string name_;
  std::filesystem::path dir_;
};

}  // namespace telewalk::io
