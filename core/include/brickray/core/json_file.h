/// @file json_file.h
/// Reading a small JSON file the user names (a transfer-function preset, a 2D transfer
/// function, a camera path, a viewer script) the one way that turns every failure into an
/// IoError naming the file. The JSON parser reads a stream's buffer directly, and libstdc++'s
/// file buffer throws std::ios_base::failure when a read fails (a folder given as the file:
/// EISDIR), which no reader caught; so the file is read whole first, then parsed.
/// Include it only from targets that link nlohmann_json.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace brickray {

/// The most bytes readTextFile() reads: a JSON file the user names is kilobytes; a device or
/// a pipe that never ends (`--tf /dev/zero`) must not fill memory.
constexpr size_t kMaxTextFileBytes = size_t(64) << 20;

/// The bytes of the file `path` (a regular file, or a pipe such as `<(...)`). Throws IoError
/// naming `path` and `what` (what the file was meant to be: "camera path") when it is missing,
/// a folder, a device or a socket, unreadable, or longer than kMaxTextFileBytes (checked as
/// it is read, so nothing more is read).
std::string readTextFile(const std::string& path, const std::string& what);

/// readTextFile(path, what) parsed as JSON. Invalid JSON, a number beyond double's range
/// ("1e400", out_of_range 406) included, is an IoError naming `path`.
nlohmann::json readJsonFile(const std::string& path, const std::string& what);

}  // namespace brickray
