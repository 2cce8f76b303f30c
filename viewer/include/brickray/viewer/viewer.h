/// @file viewer.h
/// `brickray view`: a window with an orbit/pan/zoom camera, the GPU ray caster's image under a
/// Dear ImGui panel (transfer-function editors, mode, skipping, residency settings) and a HUD.
/// Progressive: while the view changes, frames are coarse; once it rests, one full-resolution
/// frame follows and is marked final.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include <brickray/viewer/script.h>
#include <brickray/viewer/view_volume.h>
#include <brickray/viewer/viewer_settings.h>

namespace brickray::viewer {

struct ViewerOptions {
    glm::ivec2 windowSize{1280, 800};
    /// Written when the script ends (or, without a script, once the first frame is final, and
    /// then the viewer exits); also where S / F12 write (numbered) when set.
    std::string screenshot;
    std::optional<Script> script;  ///< actions run one per frame; the viewer exits after them
    bool debugGl = false;          ///< a GL debug context; KHR_debug errors end the viewer
    bool showUi = true;            ///< the panel and the HUD (--no-ui: the volume image alone)
};

/// The viewer's window: GLFW with a GL 4.5 core context (current on the creating thread for its
/// life) and Dear ImGui on it. The only code that knows GLFW.
class Window {
  public:
    /// Opens the window; throws GlError when there is no display or no GL 4.5 context.
    explicit Window(const ViewerOptions& options);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;
    struct Impl;
    Impl& impl() { return *impl_; }

  private:
    std::unique_ptr<Impl> impl_;
};

/// Runs the viewer until the window closes, Esc, or the script's end (then writes
/// options.screenshot if set). Returns the exit status. Script errors throw InputError naming
/// the file and action index.
int runViewer(Window& window, ViewVolume& volume, ViewerSettings settings,
              const ViewerOptions& options);

}  // namespace brickray::viewer
