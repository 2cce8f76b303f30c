// GLFW on X11 creates the context through GLX by default; libepoxy dispatches GL calls to it, and
// ImGui's OpenGL 3 backend loads its own few entry points. Under Xvfb this is llvmpipe, the same
// rasteriser as the headless path, so images match `brickray render`.
#include "window.h"

#include <string>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <brickray/core/error.h>

namespace brickray::viewer {
namespace {

std::string glfwErrorText() {
    const char* description = nullptr;
    glfwGetError(&description);
    return description ? description : "unknown GLFW error";
}

}  // namespace

Window::Window(const ViewerOptions& options) : impl_(std::make_unique<Impl>()) {
    if (!glfwInit())
        throw GlError("cannot open a window (is there an X display? try xvfb-run -a): " +
                      glfwErrorText());
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, options.debugGl ? GLFW_TRUE : GLFW_FALSE);
    impl_->window = glfwCreateWindow(options.windowSize.x, options.windowSize.y, "brickray view",
                                     nullptr, nullptr);
    if (!impl_->window) {
        std::string why = glfwErrorText();
        glfwTerminate();
        throw GlError("cannot create a window with an OpenGL 4.5 core context: " + why);
    }
    glfwMakeContextCurrent(impl_->window);
    // A script runs as fast as it can; a person gets frames at the display's rate.
    glfwSwapInterval(options.script ? 0 : 1);
    impl_->context = gl::Context::adoptCurrent("glfw", options.debugGl);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the working directory
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(impl_->window, true);
    ImGui_ImplOpenGL3_Init("#version 450 core");
    impl_->imguiReady = true;
}

Window::~Window() {
    if (impl_->imguiReady) {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
    impl_->context.reset();
    glfwDestroyWindow(impl_->window);
#if defined(__SANITIZE_ADDRESS__)
    // glfwTerminate unloads libGL, and LeakSanitizer then reports the driver's allocations in
    // "<unknown module>", where no suppression can name them. Under the sanitizers the libraries
    // stay loaded, so the driver's leaks carry their library names (tests/lsan.supp).
#else
    glfwTerminate();
#endif
}

bool Window::Impl::shouldClose() const {
    return glfwWindowShouldClose(window);
}

void Window::Impl::requestClose() {
    glfwSetWindowShouldClose(window, GLFW_TRUE);
}

void Window::Impl::beginFrame(double timeoutSeconds) {
    if (timeoutSeconds > 0.0)
        glfwWaitEventsTimeout(timeoutSeconds);
    else
        glfwPollEvents();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void Window::Impl::endFrame(glm::vec3 clearColor, std::vector<uint8_t>* capture) {
    ImGui::Render();
    glm::ivec2 size = framebufferSize();
    context->clearWindow(size.x, size.y, glm::vec4(clearColor, 1.0f));
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (capture) *capture = context->readWindowPixels(size.x, size.y);
    glfwSwapBuffers(window);
}

glm::ivec2 Window::Impl::framebufferSize() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window, &w, &h);
    return {w, h};
}

}  // namespace brickray::viewer

namespace brickray::viewer {

bool Window::Impl::keyPressed(ViewKey key) const {
    // ImGui 1.86 indexes keys by the backend's (GLFW's) key codes.
    switch (key) {
        case ViewKey::Reset:
            return ImGui::IsKeyPressed(GLFW_KEY_R, false);
        case ViewKey::Fit:
            return ImGui::IsKeyPressed(GLFW_KEY_F, false);
        case ViewKey::Screenshot:
            return ImGui::IsKeyPressed(GLFW_KEY_S, false) ||
                   ImGui::IsKeyPressed(GLFW_KEY_F12, false);
        case ViewKey::Quit:
            return ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false);
    }
    return false;
}

}  // namespace brickray::viewer
