// GLSL has no #include: this expands `#include "file"` lines itself and emits `#line N S`
// markers so that compile errors map back to file:line. Mesa reports the source-string number
// S as 0 whatever #line says, so the file is encoded in the line number as well:
// line = file * kLinesPerFile + line in file (decoded in gl_objects.cpp).
#include <brickray/core/shader.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <brickray/core/error.h>

namespace brickray {
namespace {

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ShaderError(path + ": cannot read shader file");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string lineMarker(int line, size_t file) {
    return "#line " + std::to_string(size_t(line) + file * gl::kLinesPerFile) + " " +
           std::to_string(file) + "\n";
}

struct Expander {
    std::string directory;
    ShaderSource* out;
    std::set<std::string> seen;

    void expand(const std::string& name, const std::string& includedFrom) {
        std::string path = (std::filesystem::path(directory) / name).string();
        if (!seen.insert(path).second) return;  // each file once: includes are idempotent
        std::string text;
        try {
            text = readFile(path);
        } catch (const ShaderError&) {
            throw ShaderError(
                path + ": cannot read shader file" +
                (includedFrom.empty() ? "" : " (included from " + includedFrom + ")"));
        }
        size_t fileIndex = out->files.size();
        out->files.push_back(path);
        out->text += lineMarker(1, fileIndex);
        std::istringstream in(text);
        std::string line;
        for (int lineNo = 1; std::getline(in, line); ++lineNo) {
            size_t start = line.find_first_not_of(" \t");
            if (start != std::string::npos && line.compare(start, 8, "#include") == 0) {
                // <...> includes are the C++ side of a shared header (inside #ifdef __cplusplus).
                if (line.find('<', start) != std::string::npos) {
                    out->text += "\n";
                    continue;
                }
                size_t q0 = line.find('"', start), q1 = line.rfind('"');
                if (q0 == std::string::npos || q1 <= q0)
                    throw ShaderError(path + ":" + std::to_string(lineNo) + ": malformed #include");
                expand(line.substr(q0 + 1, q1 - q0 - 1), path + ":" + std::to_string(lineNo));
                out->text += lineMarker(lineNo + 1, fileIndex);
                continue;
            }
            out->text += line + "\n";
            // Lines of an inactive #if branch (an include expanded there, say) still count, and
            // the #line markers inside it are ignored: re-mark after every conditional.
            if (start != std::string::npos &&
                (line.compare(start, 6, "#endif") == 0 || line.compare(start, 5, "#else") == 0 ||
                 line.compare(start, 5, "#elif") == 0))
                out->text += lineMarker(lineNo + 1, fileIndex);
        }
    }
};

}  // namespace

ShaderLibrary::ShaderLibrary() {
    const char* env = std::getenv("BRICKRAY_SHADER_DIR");
    directory_ = env && *env ? env : BRICKRAY_SOURCE_SHADER_DIR;
}

ShaderLibrary::ShaderLibrary(std::string directory) : directory_(std::move(directory)) {}

ShaderSource ShaderLibrary::load(const std::string& name,
                                 const std::map<std::string, std::string>& defines) const {
    ShaderSource src;
    src.text = "#version 450 core\n";
    for (const auto& [key, value] : defines) src.text += "#define " + key + " " + value + "\n";
    Expander expander{directory_, &src, {}};
    expander.expand(name, "");
    return src;
}

gl::ComputeProgram ShaderLibrary::compute(const std::string& name,
                                          const std::map<std::string, std::string>& defines) const {
    ShaderSource src = load(name, defines);
    return gl::ComputeProgram(src.text, src.files);
}

}  // namespace brickray
