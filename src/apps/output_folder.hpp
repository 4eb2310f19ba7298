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

/// checkOutputFolder, and unless `force` the folder must not hold any file yet (or not exist): a report, a
/// bundle or a recording is not mixed with an earlier one, nor written over it, unless the user asks
/// (--force). Otherwise why not, naming the folder and what it holds.
std::string checkFreshOutputFolder(const std::filesystem::path& dir, bool force);

/// Empty when the file `path` can be written: it is a regular file that may be written, or it does
/// not exist yet in an existing folder that checkOutputFolder passes. A folder, a device (/dev/full) or a
/// pipe is refused: output files are logs and keys that must be complete on disk. Otherwise why not,
/// naming the file.
std::string checkOutputFile(const std::filesystem::path& path);

/// A run's optional outputs (empty paths are not asked for), checked before the run starts so that a
/// walk never ends with "cannot write" after minutes: the first problem, prefixed with its option
/// ("--log: ..."), or empty. The --record-qp folder must be empty unless `force`.
std::string checkRunOutputs(const std::filesystem::path& log, const std::filesystem::path& record_qp,
                            const std::filesystem::path& timing_profile = {}, bool force = false);

}  // namespace telewalk::apps
