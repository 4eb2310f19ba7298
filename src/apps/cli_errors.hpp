#pragma once
// The tool's errors: one line on stderr as always and, when the command line asks for --json, also one
// JSON object on stdout ({"error", "file", "line", "column", "key", "command", "telewalk_version"}), so a
// script that reads stdout gets an answer it can parse whether the command ran or not. The exit code is
// the caller's, unchanged.
#include <exception>
#include <string>
#include <string_view>

namespace telewalk::apps {

/// Set once by main from the command line (any `--json`).
void setJsonErrors(bool on);
bool jsonErrors();

/// "telewalk COMMAND: " + e.what() on stderr; an io::ConfigError gives file, line, column and key.
void reportError(std::string_view command, const std::exception& e);
/// "telewalk COMMAND: " + text on stderr; `key` is the option or key at fault ("--report"), if known.
void reportError(std::string_view command, std::string_view text, std::string_view key = {});

/// The option a message blames when it starts with one ("--rates: ..." -> "--rates"), else empty.
std::string optionOf(std::string_view text);

}  // namespace telewalk::apps
