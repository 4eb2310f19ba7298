#include "apps/cli_errors.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "io/config.hpp"
#include "io/json_writer.hpp"
#include "runtime/deploy_bundle.hpp"

namespace telewalk::apps {

namespace {

bool g_json_errors = false;

struct Where {
  std::string file, key;
  int line = 0, column = 0;
};

void print(std::string_view command, std::string_view text, std::string_view reason, const Where& where) {
  if (command.empty())
    fmt::print(stderr, "telewalk: {}\n", text);
  else
    fmt::print(stderr, "telewalk {}: {}\n", command, text);
  if (!g_json_errors) return;
  io::JsonWriter w;
  w.beginObject();
  // "error: " is the text line's word for it; the JSON says so by its key.
  if (reason.rfind("error: ", 0) == 0) reason.remove_prefix(7);
  w.field("error", reason);
  w.field("message", text);
  // Unknown parts are null, so that a reader can test them without guessing at a sentinel.
  auto text_or_null = [&](const char* key, std::string_view v) {
    w.key(key);
    if (v.empty())
      w.null();
    else
      w.value(v);
  };
  auto number_or_null = [&](const char* key, int v) {
    w.key(key);
    if (v > 0)
      w.value(v);
    else
      w.null();
  };
  text_or_null("file", where.file);
  number_or_null("line", where.line);
  number_or_null("column", where.column);
  text_or_null("key", where.key);
  text_or_null("command", command);
  w.field("telewalk_version", runtime::telewalkVersion());
  w.endObject();
  std::fflush(stdout);
  fmt::print("{}\n", w.str());
  std::fflush(stdout);
}

}  // namespace

void setJsonErrors(bool on) { g_json_errors = on; }
bool jsonErrors() { return g_json_errors; }

std::string optionOf(std::string_view text) {
  if (text.rfind("error: ", 0) == 0) text.remove_prefix(7);
  if (text.rfind("--", 0) != 0) return {};
  const std::size_t end = text.find_first_of(": =");
  return std::string(text.substr(0, end));
}

void reportError(std::string_view command, const std::exception& e) {
  if (const auto* c = dynamic_cast<const io::ConfigError*>(&e)) {
    print(command, c->what(), c->reason(), {c->file(), c->key(), c->line(), c->column()});
    return;
  }
  const std::string_view text = e.what();
  print(command, text, text, {{}, optionOf(text), 0, 0});
}

void reportError(std::string_view command, std::string_view text, std::string_view key) {
  print(command, text, text, {{}, key.empty() ? optionOf(text) : std::string(key), 0, 0});
}

}  // namespace telewalk::apps
