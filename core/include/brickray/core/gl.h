/// @file gl.h
/// The only place OpenGL is spoken: a headless GL 4.5 context through EGL (or a window's context,
/// adopted), and typed RAII handles for the few object kinds brickray uses (buffers, textures,
/// compute programs). Stage interfaces use these types, never raw GLuint or GL enums.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace brickray::gl {

/// An OpenGL 4.5 core context, current on the creating thread for its lifetime: a headless one
/// through EGL, or the context of a window that a window toolkit created (the viewer's).
class Context {
  public:
    /// Tries the Mesa surfaceless platform, then the EGL device platform. Throws GlError that
    /// says what is missing when neither gives a GL 4.5 context. With `debug`, KHR_debug
    /// messages of high/medium severity (errors) are collected, see takeDebugErrors().
    static std::unique_ptr<Context> createHeadless(bool debug = true);
    /// The windowed path: wraps the context that a window toolkit (the viewer's GLFW window) has
    /// made current on this thread. The window owns that context, so destroying this object
    /// leaves it alone; core itself knows nothing of windows. `platform` names the toolkit
    /// ("glfw"). Throws GlError when no context is current or it is older than GL 4.5. `debug`
    /// as for createHeadless() (the context must have been created with the debug flag).
    static std::unique_ptr<Context> adoptCurrent(const std::string& platform, bool debug = true);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    std::string renderer() const;  ///< GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    std::string version() const;   ///< GL_VERSION
    /// "surfaceless" or "device" (headless), or the toolkit given to adoptCurrent()
    std::string platform() const { return platform_; }

    /// GL errors reported through KHR_debug since the last call; clears the list.
    std::vector<std::string> takeDebugErrors();

    /// Waits until the GPU has finished all submitted work.
    void finish();

    /// Binds the default framebuffer (the window), sets the viewport to width x height and clears
    /// it to `color`: the start of a window's frame.
    void clearWindow(int width, int height, glm::vec4 color) const;
    /// Reads width x height pixels of the default framebuffer's back buffer (a window's picture
    /// before it is swapped) as RGBA8, row 0 at the top.
    std::vector<uint8_t> readWindowPixels(int width, int height) const;

    struct Egl;  ///< EGL state (opaque)

  private:
    Context() = default;
    std::unique_ptr<Egl> egl_;
    std::string platform_;
};

/// Texel formats brickray uses. Normalised formats read as float in [0,1] ([-1,1] for SNORM).
enum class Format { R8, R16, R16Snorm, R32F, R32UI, RGBA32F, R8UI, RG32F };

/// Bytes per texel of a format.
size_t formatSize(Format format);

/// Waits until the GPU has finished all submitted work (glFinish).
void finish();

/// GL_MAX_3D_TEXTURE_SIZE of the current context.
int max3DTextureSize();
/// GL_MAX_SHADER_STORAGE_BLOCK_SIZE of the current context, in bytes.
size_t maxStorageBlockBytes();
/// Whether the current context has the GL extension `name` (e.g. "GL_ARB_shader_clock").
bool hasExtension(const char* name);
/// The most bytes one texture may take. GL has no query for it: this is the environment's
/// BRICKRAY_MAX_TEXTURE_MIB when set (tests force a small limit with it), otherwise no bound
/// (size_t max); allocations beyond what the driver really holds are caught by Texture's
/// allocation check instead.
size_t maxTextureBytes();

/// Move-only owner of one GL object name; `deleter` frees it.
class Handle {
  public:
    using Deleter = void (*)(uint32_t);
    Handle() = default;
    Handle(uint32_t name, Deleter deleter) : name_(name), deleter_(deleter) {}
    ~Handle() { reset(); }
    Handle(Handle&& o) noexcept : name_(o.name_), deleter_(o.deleter_) { o.name_ = 0; }
    Handle& operator=(Handle&& o) noexcept;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    uint32_t name() const { return name_; }
    explicit operator bool() const { return name_ != 0; }
    void reset();

  private:
    uint32_t name_ = 0;
    Deleter deleter_ = nullptr;
};

/// A buffer object, bound as a shader storage or uniform block.
class Buffer {
  public:
    Buffer() = default;
    /// Immutable storage of `bytes` bytes, initialised from `data` (or zero when null).
    Buffer(size_t bytes, const void* data = nullptr);
    size_t size() const { return bytes_; }
    void upload(size_t offset, size_t bytes, const void* data);
    void download(size_t offset, size_t bytes, void* data) const;
    void clear();  ///< all bytes zero
    void bindStorage(uint32_t binding) const;
    void bindUniform(uint32_t binding) const;
    uint32_t name() const { return handle_.name(); }

  private:
    Handle handle_;
    size_t bytes_ = 0;
};

/// A 2D or 3D texture (2D when size.z == 0), one mip level, clamp-to-edge.
class Texture {
  public:
    Texture() = default;
    /// Allocates the texture. Throws GlError when it is over maxTextureBytes(), or, for textures
    /// of 64 MiB and more, when the driver reports GL_OUT_OF_MEMORY or the storage did not take:
    /// some drivers (llvmpipe near 2 GiB) fail without an error, so the last texel is written
    /// and read back.
    Texture(glm::ivec3 size, Format format, bool linearFilter);
    glm::ivec3 size() const { return size_; }
    Format format() const { return format_; }
    size_t bytes() const;
    /// Uploads a box of texels, tightly packed in the texture's own format.
    void upload(glm::ivec3 offset, glm::ivec3 extent, const void* data);
    /// Reads back the whole texture in its own format.
    void download(void* data, size_t bytes) const;
    /// Reads back a box of texels (extent.z ignored for a 2D texture), tightly packed.
    void download(glm::ivec3 offset, glm::ivec3 extent, void* data, size_t bytes) const;
    void bindSampler(uint32_t unit) const;
    /// Binds as an image for imageLoad/imageStore (GLSL format qualifier must match).
    void bindImage(uint32_t unit, bool write) const;
    uint32_t name() const { return handle_.name(); }
    explicit operator bool() const { return bool(handle_); }

  private:
    void checkAllocated(bool large);

    Handle handle_;
    glm::ivec3 size_{0};
    Format format_ = Format::R8;
};

/// Preprocessed shader text numbers line L of file F as F * kLinesPerFile + L (see shader.h).
constexpr size_t kLinesPerFile = 100000;

/// Copies all of `src` into `dst` at texel `dstOffset` (same format; glCopyImageSubData).
void copyTexture(const Texture& src, const Texture& dst, glm::ivec3 dstOffset);

/// A linked compute program.
class ComputeProgram {
  public:
    ComputeProgram() = default;
    /// Compiles and links already-preprocessed GLSL; `sourceNames[i]` names the file whose
    /// text carries `#line N i` markers, so that driver messages become "file:line: message".
    ComputeProgram(const std::string& source, const std::vector<std::string>& sourceNames);
    void use() const;
    /// Sets a uniform by name (ignored when the program does not use it).
    void setUniform(const char* name, glm::ivec4 value) const;
    void setUniform(const char* name, glm::vec4 value) const;
    /// glDispatchCompute followed by a barrier for storage, image and fetch accesses.
    void dispatch(glm::uvec3 groups) const;
    uint32_t name() const { return handle_.name(); }

  private:
    Handle handle_;
};

}  // namespace brickray::gl
