// Headless GL through EGL: Mesa's surfaceless platform first (no X, no devices needed; llvmpipe
// on these machines), then the EGL device platform (picks an NVIDIA GPU where there is one).
// BRICKRAY_EGL_PLATFORM=device|surfaceless forces one of them. The windowed path adopts a
// context a window toolkit made current (GLX or EGL; libepoxy dispatches to either), owning
// nothing.
#include <brickray/core/gl.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <brickray/core/error.h>

namespace brickray::gl {

struct Context::Egl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    bool owned = true;  ///< false for an adopted (window) context: its toolkit destroys it
    std::mutex mutex;
    std::vector<std::string> debugErrors;
};

namespace {

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

/// Initialises `display` and creates a current GL 4.5 core context on it, or returns a reason.
std::string tryContext(EGLDisplay display, bool debug, EGLContext* out) {
    if (display == EGL_NO_DISPLAY) return "no display";
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) return "eglInitialize failed";
    const char* ext = eglQueryString(display, EGL_EXTENSIONS);
    if (!hasExtension(ext, "EGL_KHR_no_config_context") &&
        !hasExtension(ext, "EGL_MESA_configless_context"))
        return "EGL_KHR_no_config_context is missing";
    if (!hasExtension(ext, "EGL_KHR_surfaceless_context"))
        return "EGL_KHR_surfaceless_context is missing";
    if (!eglBindAPI(EGL_OPENGL_API)) return "eglBindAPI(EGL_OPENGL_API) failed";
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                              4,
                              EGL_CONTEXT_MINOR_VERSION,
                              5,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK,
                              EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_CONTEXT_OPENGL_DEBUG,
                              debug ? EGL_TRUE : EGL_FALSE,
                              EGL_NONE};
    EGLContext ctx = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (ctx == EGL_NO_CONTEXT) return "no OpenGL 4.5 core context (eglCreateContext failed)";
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        eglDestroyContext(display, ctx);
        return "eglMakeCurrent without a surface failed";
    }
    *out = ctx;
    return {};
}

EGLDisplay surfacelessDisplay(const char* clientExt) {
    if (!hasExtension(clientExt, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
    // The EXT entry point: plain eglGetPlatformDisplay aborts in libepoxy before a display exists.
    return eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
}

std::vector<EGLDisplay> deviceDisplays(const char* clientExt) {
    std::vector<EGLDisplay> out;
    if (!hasExtension(clientExt, "EGL_EXT_platform_device") ||
        !hasExtension(clientExt, "EGL_EXT_device_enumeration"))
        return out;
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (!eglQueryDevicesEXT(16, devices, &count)) return out;
    for (EGLint i = 0; i < count; ++i)
        out.push_back(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr));
    return out;
}

void GLAPIENTRY debugCallback(GLenum source, GLenum type, GLuint, GLenum severity, GLsizei,
                              const GLchar* message, const void* user) {
    if (type != GL_DEBUG_TYPE_ERROR && severity != GL_DEBUG_SEVERITY_HIGH) return;
    // Compile failures reach the caller as ShaderError with file:line; not a GL misuse.
    if (source == GL_DEBUG_SOURCE_SHADER_COMPILER) return;
    auto* egl = static_cast<Context::Egl*>(const_cast<void*>(user));
    std::lock_guard<std::mutex> lock(egl->mutex);
    egl->debugErrors.emplace_back(message);
}

void installDebugCallback(Context::Egl* egl) {
    if (!epoxy_has_gl_extension("GL_KHR_debug")) return;
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(debugCallback, egl);
}

}  // namespace

std::unique_ptr<Context> Context::createHeadless(bool debug) {
    std::unique_ptr<Context> ctx(new Context);
    ctx->egl_ = std::make_unique<Egl>();
    const char* clientExt = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!clientExt)
        throw GlError(
            "EGL has no client extensions: is libegl1 with a vendor library "
            "(libegl-mesa0) installed?");
    const char* force = std::getenv("BRICKRAY_EGL_PLATFORM");
    std::string want = force ? force : "";
    std::string reasons;
    auto attempt = [&](EGLDisplay display, const char* platform) {
        EGLContext c = EGL_NO_CONTEXT;
        std::string why = tryContext(display, debug, &c);
        if (why.empty()) {
            ctx->egl_->display = display;
            ctx->egl_->context = c;
            ctx->platform_ = platform;
            return true;
        }
        if (display != EGL_NO_DISPLAY) eglTerminate(display);
        reasons += std::string(reasons.empty() ? "" : "; ") + platform + ": " + why;
        return false;
    };
    bool ok = false;
    if (want != "device") ok = attempt(surfacelessDisplay(clientExt), "surfaceless");
    if (!ok && want != "surfaceless")
        for (EGLDisplay d : deviceDisplays(clientExt))
            if ((ok = attempt(d, "device"))) break;
    if (!ok)
        throw GlError("no headless OpenGL 4.5 context through EGL (" +
                      (reasons.empty() ? std::string("neither EGL_MESA_platform_surfaceless nor "
                                                     "EGL_EXT_platform_device is available")
                                       : reasons) +
                      "); install libegl-mesa0 and libgl1-mesa-dri for llvmpipe");
    if (debug) installDebugCallback(ctx->egl_.get());
    return ctx;
}

std::unique_ptr<Context> Context::adoptCurrent(const std::string& platform, bool debug) {
    // libepoxy answers 0 when no context is current, and 45 for GL 4.5.
    int version = epoxy_gl_version();
    if (version == 0) throw GlError(platform + ": no OpenGL context is current on this thread");
    if (version < 45 || !epoxy_has_gl_extension("GL_ARB_compute_shader"))
        throw GlError(platform + ": the window's OpenGL context is " +
                      std::to_string(version / 10) + "." + std::to_string(version % 10) +
                      ", brickray needs 4.5 core");
    std::unique_ptr<Context> ctx(new Context);
    ctx->egl_ = std::make_unique<Egl>();
    ctx->egl_->owned = false;
    ctx->platform_ = platform;
    if (debug) installDebugCallback(ctx->egl_.get());
    return ctx;
}

void Context::clearWindow(int width, int height, glm::vec4 color) const {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, width, height);
    glClearColor(color.r, color.g, color.b, color.a);
    glClear(GL_COLOR_BUFFER_BIT);
}

std::vector<uint8_t> Context::readWindowPixels(int width, int height) const {
    std::vector<uint8_t> rows(size_t(width) * size_t(height) * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    // GL's row 0 is the bottom; images here start at the top.
    size_t stride = size_t(width) * 4;
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(rows.begin() + std::ptrdiff_t(size_t(y) * stride),
                         rows.begin() + std::ptrdiff_t(size_t(y + 1) * stride),
                         rows.begin() + std::ptrdiff_t(size_t(height - 1 - y) * stride));
    return rows;
}

Context::~Context() {
    if (!egl_) return;
    if (!egl_->owned) {
        // The window's context outlives this object: it must not call back into freed state.
        if (epoxy_has_gl_extension("GL_KHR_debug")) glDebugMessageCallback(nullptr, nullptr);
        return;
    }
    if (egl_->context != EGL_NO_CONTEXT) {
        eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(egl_->display, egl_->context);
    }
    if (egl_->display != EGL_NO_DISPLAY) eglTerminate(egl_->display);
}

std::string Context::renderer() const {
    return reinterpret_cast<const char*>(glGetString(GL_RENDERER));
}
std::string Context::version() const {
    return reinterpret_cast<const char*>(glGetString(GL_VERSION));
}

std::vector<std::string> Context::takeDebugErrors() {
    std::lock_guard<std::mutex> lock(egl_->mutex);
    std::vector<std::string> out;
    out.swap(egl_->debugErrors);
    return out;
}

void Context::finish() {
    glFinish();
}

}  // namespace brickray::gl
