/// @file shader.h
/// Loading GLSL from the shader folder with #include, so that the shared C++/GLSL layout
/// header (br_shared.h) is one file used by both sides. Errors name the file and line.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <brickray/core/gl.h>

namespace brickray {

/// A shader source with its includes expanded.
struct ShaderSource {
    std::string text;                ///< with a #version line and #line markers
    std::vector<std::string> files;  ///< paths by GLSL source-string number
};

/// Finds, preprocesses and compiles shaders from a folder.
class ShaderLibrary {
  public:
    /// The folder: $BRICKRAY_SHADER_DIR when set, else the source tree's shaders/ folder.
    ShaderLibrary();
    explicit ShaderLibrary(std::string directory);

    const std::string& directory() const { return directory_; }

    /// Reads `name` (relative to the folder) and expands `#include "file"` lines (relative to
    /// the folder, each file once). `defines` become `#define KEY VALUE` after #version.
    /// Throws ShaderError "path: cannot read shader file" for a missing file.
    ShaderSource load(const std::string& name,
                      const std::map<std::string, std::string>& defines = {}) const;

    /// load() then compile and link; throws ShaderError "file:line: message" on failure.
    gl::ComputeProgram compute(const std::string& name,
                               const std::map<std::string, std::string>& defines = {}) const;

  private:
    std::string directory_;
};

}  // namespace brickray
