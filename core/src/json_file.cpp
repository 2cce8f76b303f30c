#include <brickray/core/json_file.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>

#include <brickray/core/error.h>

namespace brickray {

std::string readTextFile(const std::string& path, const std::string& what) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::file_status status = fs::status(path, ec);
    if (ec) throw IoError(path, "cannot open " + what + ": " + ec.message());
    if (fs::is_directory(status)) throw IoError(path, "cannot open " + what + ": is a folder");
    if (fs::is_character_file(status) || fs::is_block_file(status) || fs::is_socket(status))
        throw IoError(path, "cannot open " + what + ": is a device, not a file");
    // Plain stdio: a failed read is an error flag, never an exception.
    std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
    if (!file)
        throw IoError(path, "cannot open " + what + ": " + std::generic_category().message(errno));
    std::string text;
    char chunk[1 << 16];
    while (size_t n = std::fread(chunk, 1, sizeof chunk, file.get())) {
        if (text.size() + n > kMaxTextFileBytes)
            throw IoError(path, "cannot read " + what + ": longer than " +
                                    std::to_string(kMaxTextFileBytes >> 20) + " MiB");
        text.append(chunk, n);
    }
    if (std::ferror(file.get()))
        throw IoError(path, "cannot read " + what + ": " + std::generic_category().message(errno));
    return text;
}

nlohmann::json readJsonFile(const std::string& path, const std::string& what) {
    std::string text = readTextFile(path, what);
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        // Not only parse_error: a number beyond double's range ("1e400") is out_of_range (406).
        throw IoError(path, std::string("invalid JSON: ") + e.what());
    }
}

}  // namespace brickray
