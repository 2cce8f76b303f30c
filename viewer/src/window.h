// The viewer's window (private): GLFW, its GL 4.5 core context adopted as a gl::Context, and
// Dear ImGui's GLFW + OpenGL 3 backends. Input reaches the viewer through ImGui's io (mouse
// delta, wheel, keys by GLFW key code in ImGui 1.86), so that the panel and the view agree on
// who owns a click.
#pragma once

#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/core/gl.h>
#include <brickray/viewer/viewer.h>

struct GLFWwindow;

namespace brickray::viewer {

/// The keys the viewer answers to.
enum class ViewKey { Reset, Fit, Screenshot, Quit };

struct Window::Impl {
    GLFWwindow* window = nullptr;
    std::unique_ptr<gl::Context> context;
    bool imguiReady = false;

    bool shouldClose() const;
    void requestClose();
    /// Waits for input up to `timeoutSeconds` (0: just polls), then starts an ImGui frame.
    void beginFrame(double timeoutSeconds);
    /// Draws ImGui over a cleared window; with `capture`, reads the window back before the swap.
    void endFrame(glm::vec3 clearColor, std::vector<uint8_t>* capture = nullptr);
    glm::ivec2 framebufferSize() const;
    /// True in the frame a key of `key` went down (R, F, S or F12, Esc).
    bool keyPressed(ViewKey key) const;
};

}  // namespace brickray::viewer
