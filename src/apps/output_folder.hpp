#pragma once
// Output folders are checked before a command starts its work (a bench or deploy run takes minutes),
// without creating anything: a refused run leaves no trace.
#include <filesystem>
#include <string>

namespace telewalk::apps {

/// Empty when files can be written in `dir`: it is a writable folder, or it does not exist yet and
/// its nearest existing ancestor is a writable folder (so that create_directories will work).
/// Otherwise why not, naming the folder.
std::string checkOutputFolder(const std::filesystem::path& dir);

}  // namespace telewalk::apps
