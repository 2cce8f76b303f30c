// The viewer's frame loop. A version number counts every change of view or settings; a frame
// renders only when the version moved on since the last image or the last image was coarse.
// While the view is being dragged (or a panel widget is held) frames are coarse, 1/coarseScale
// of the window's resolution; when it rests, a coarse frame (if the change came without a drag)
// and then one full-resolution frame follow, and that one is final. On llvmpipe a full frame
// of a 256^3 volume takes about half a second, a coarse one at 1/4 about 1/16 of that.
#include <brickray/viewer/viewer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <imgui.h>

#include <brickray/core/error.h>
#include <brickray/core/image.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/viewer/orbit_camera.h>

#include "panel.h"
#include "window.h"

namespace brickray::viewer {
namespace {

constexpr double kOrbitDegreesPerPixel = 0.4;
constexpr double kZoomPerWheelStep = 1.1;
constexpr double kIdleWaitSeconds = 0.25;
/// The full frame waits until the view has rested this long, so that a run of wheel steps or
/// key presses does not stall on a full frame after each.
constexpr double kRestSeconds = 0.15;

/// The rendered image composited over the background (alpha 1), as it is shown and saved.
std::vector<glm::vec4> composite(const Image& image, glm::vec3 background) {
    std::vector<glm::vec4> out(image.pixels.size());
    for (size_t i = 0; i < out.size(); ++i)
        out[i] =
            glm::vec4(glm::vec3(image.pixels[i]) + (1.0f - image.pixels[i].a) * background, 1.0f);
    return out;
}

class ViewerLoop {
  public:
    ViewerLoop(Window::Impl& window, ViewVolume& volume, ViewerSettings settings,
               const ViewerOptions& options)
        : window_(window), volume_(volume), settings_(std::move(settings)), options_(options) {
        camera_.reset();
    }

    int run() {
        while (!window_.shouldClose()) {
            window_.beginFrame(idle() ? kIdleWaitSeconds : resting() ? 0.02 : 0.0);
            handleInput();
            if (!runScript()) break;
            if (volume_.update(camera_.camera(volume_.desc()), settings_)) refresh();
            renderIfNeeded();
            drawFrame();
            checkGlErrors();
        }
        return 0;
    }

  private:
    /// The full-resolution image of the current view, with nothing it wants still streaming in
    /// (final), or with nothing more that will (converged coarser: the status says why).
    bool final() const {
        ResidencyStatus s = volume_.status();
        return renderedVersion_ == version_ && renderedFull_ &&
               (s.outstandingRequests == 0 || s.converged);
    }
    /// Nothing to do until the next event: a person's viewer sleeps instead of spinning.
    bool idle() const { return final() && !options_.script && options_.screenshot.empty(); }
    /// A coarse image of the current view is shown and the full one waits for the rest time.
    bool resting() const { return renderedVersion_ == version_ && !renderedFull_; }
    /// The view has not changed for kRestSeconds: a run of wheel steps or key presses gets
    /// coarse frames, and one full frame after the last.
    bool rested() const { return ImGui::GetTime() - lastChangeSeconds_ >= kRestSeconds; }

    /// New data for the same view (bricks arrived, a new residency manager): the full image is
    /// drawn again, without a coarse frame first. A coarse frame would ask for coarser bricks
    /// than the full one, and under a tight budget the two would evict each other forever.
    void refresh() {
        if (renderedVersion_ == version_) renderedFull_ = false;
    }

    /// Every change of view or settings: the next frame is coarse, the full one waits.
    void touch() {
        ++version_;
        lastChangeSeconds_ = ImGui::GetTime();
    }

    void handleInput() {
        ImGuiIO& io = ImGui::GetIO();
        viewDragging_ = false;
        if (!io.WantCaptureMouse) {
            glm::dvec2 d(io.MouseDelta.x, io.MouseDelta.y);
            double height = std::max(io.DisplaySize.y, 1.0f);
            if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
                viewDragging_ = true;
                if (d != glm::dvec2(0.0))
                    changeCamera([&] {
                        camera_.orbit(-d.x * kOrbitDegreesPerPixel, d.y * kOrbitDegreesPerPixel);
                    });
            } else if (ImGui::IsMouseDown(ImGuiMouseButton_Right) ||
                       ImGui::IsMouseDown(ImGuiMouseButton_Middle)) {
                viewDragging_ = true;
                if (d != glm::dvec2(0.0))
                    changeCamera([&] { camera_.pan(volume_.desc(), -d.x / height, d.y / height); });
            }
            if (io.MouseWheel != 0.0f)
                changeCamera([&] { camera_.zoom(std::pow(kZoomPerWheelStep, io.MouseWheel)); });
        }
        if (io.WantCaptureKeyboard) return;
        if (window_.keyPressed(ViewKey::Reset)) changeCamera([&] { camera_.reset(); });
        if (window_.keyPressed(ViewKey::Fit)) changeCamera([&] { camera_.fit(volume_.desc()); });
        if (window_.keyPressed(ViewKey::Screenshot)) writeScreenshot(nextScreenshotPath(), false);
        if (window_.keyPressed(ViewKey::Quit)) window_.requestClose();
    }

    template <typename Change>
    void changeCamera(Change&& change) {
        change();
        touch();
    }

    /// Runs the next script action (one per frame). Returns false when the viewer should exit.
    bool runScript() {
        if (!options_.script) {
            if (options_.screenshot.empty() || !final()) return true;
            writeScreenshot(options_.screenshot, false);
            return false;
        }
        const Script& script = *options_.script;
        if (nextAction_ == script.actions.size()) {
            if (!final()) return true;  // the closing screenshot shows the final image
            if (!options_.screenshot.empty()) writeScreenshot(options_.screenshot, false);
            return false;
        }
        try {
            if (apply(script.actions[nextAction_])) ++nextAction_;
        } catch (const Error& e) {
            throw InputError(scriptContext(script, nextAction_) + e.what());
        }
        return true;
    }

    /// Applies one action; false while it waits.
    bool apply(const ScriptAction& a) {
        if (a.waitFinal) {
            if (!final()) return false;
            // Say how the wait ended: final, or converged coarser (and why).
            ResidencyStatus s = volume_.status();
            std::fprintf(stderr, "brickray: view %s\n",
                         s.coarserReason.empty()
                             ? "final"
                             : ("converged coarser (" + s.coarserReason + ")").c_str());
            return true;
        }
        if (a.waitFrames > 0 && ++waitedFrames_ < a.waitFrames) return false;
        waitedFrames_ = 0;
        const VolumeDesc& desc = volume_.desc();
        RenderSettings& r = settings_.render;
        if (a.orbit) camera_.orbit(a.orbit->x, a.orbit->y);
        if (a.zoom) camera_.zoom(*a.zoom);
        if (a.pan) camera_.pan(desc, a.pan->x, a.pan->y);
        if (a.reset) camera_.reset();
        if (a.fit) camera_.fit(desc);
        if (a.tf) r.transferFunction = TransferFunction::parse(*a.tf), settings_.use2D = false;
        if (a.tf2d)
            settings_.transferFunction2D = TransferFunction2D::readJson(*a.tf2d),
            settings_.use2D = true;
        if (a.mode) r.mode = *a.mode;
        if (a.iso) r.isoValue = *a.iso;
        if (a.method) r.method = *a.method;
        if (a.step) r.stepVoxels = *a.step;
        if (a.region) {
            if (volume_.gpu().layout.brickSize % *a.region != 0)
                throw InputError("region " + std::to_string(*a.region) +
                                 " does not divide the brick size " +
                                 std::to_string(volume_.gpu().layout.brickSize));
            r.regionSize = *a.region;
        }
        if (a.orbit || a.zoom || a.pan || a.reset || a.fit || a.tf || a.tf2d || a.mode || a.iso ||
            a.method || a.step || a.region)
            touch();
        // The image shown now: after a "wait": "final", the full-resolution one.
        if (a.screenshot) writeScreenshot(*a.screenshot, a.screenshotWindow);
        return true;
    }

    /// The frame's settings at 1/scale of the window's resolution.
    RenderSettings frameSettings(int scale) const {
        RenderSettings r = settings_.render;
        glm::ivec2 size = glm::max(window_.framebufferSize() / scale, glm::ivec2(1));
        r.width = size.x, r.height = size.y;
        r.transferFunction2D.reset();
        if (settings_.use2D && r.mode == RenderMode::Dvr)
            r.transferFunction2D = settings_.transferFunction2D;
        return r;
    }

    void renderIfNeeded() {
        glm::ivec2 windowSize = window_.framebufferSize();
        if (windowSize != windowSize_) {  // a resized window gets images of its new size
            windowSize_ = windowSize;
            touch();
        }
        bool interacting = viewDragging_ || ImGui::IsAnyItemActive();
        int coarse = std::max(settings_.coarseScale, 1);
        if (renderedVersion_ != version_)
            render(coarse, coarse == 1);  // coarse first
        else if (!renderedFull_ && !interacting && rested())
            render(1, true);  // then the full image
    }

    void render(int scale, bool full) {
        RenderSettings r = frameSettings(scale);
        RenderStats stats;
        try {
            validate(r);
            Camera camera = camera_.camera(volume_.desc());
            image_ = raycaster_.render(volume_.gpu(), &volume_.skipMaps(r.regionSize), camera, r,
                                       &stats);
            volume_.afterRender();
            panel_.renderError.clear();
        } catch (const InputError& e) {
            // A setting the renderer refuses (e.g. voxel-classified with a 2D function): say so
            // and keep the last image; a script stops here.
            panel_.renderError = e.what();
            if (options_.script)
                throw InputError(
                    scriptContext(*options_.script, nextAction_ ? nextAction_ - 1 : 0) + e.what());
        }
        renderedVersion_ = version_;
        renderedFull_ = full;
        hud_.frameMs = stats.frameMs;
        hud_.samplesPerRay = stats.rays ? double(stats.samples) / double(stats.rays) : 0.0;
        if (stats.skipmapMs > 0.0) hud_.skipmapMs = stats.skipmapMs;
        hud_.imageSize = {image_.width, image_.height};
        upload();
    }

    void upload() {
        if (image_.pixels.empty()) return;
        glm::ivec3 size(image_.width, image_.height, 0);
        if (!texture_ || texture_.size() != size)
            texture_ = gl::Texture(size, gl::Format::RGBA32F, true);
        std::vector<glm::vec4> pixels = composite(image_, settings_.background);
        texture_.upload(glm::ivec3(0), glm::ivec3(image_.width, image_.height, 1), pixels.data());
    }

    void drawFrame() {
        ImGuiIO& io = ImGui::GetIO();
        if (texture_)
            ImGui::GetBackgroundDrawList()->AddImage(
                reinterpret_cast<ImTextureID>(intptr_t(texture_.name())), ImVec2(0, 0),
                io.DisplaySize);
        glm::vec3 background = settings_.background;
        if (options_.showUi && drawPanel(settings_, volume_, panel_)) touch();
        if (settings_.background != background) upload();
        hud_.residency = volume_.status();
        hud_.budgetBytes = settings_.gpuBudgetBytes;
        hud_.final = final();
        if (options_.showUi) drawHud(hud_);
        std::vector<uint8_t> capture;
        window_.endFrame(settings_.background, windowShot_.empty() ? nullptr : &capture);
        if (!windowShot_.empty()) writeWindow(capture);
    }

    void writeScreenshot(const std::string& path, bool window) {
        if (window) {
            windowShot_ = path;  // read back after this frame's panel is drawn
            return;
        }
        if (image_.pixels.empty()) throw InputError("no image rendered yet to save as " + path);
        writeImage(image_, path, settings_.background);
        std::printf("%s\n", std::filesystem::absolute(path).string().c_str());
        std::fflush(stdout);
    }

    void writeWindow(const std::vector<uint8_t>& rgba) {
        glm::ivec2 size = window_.framebufferSize();
        Image shot(size.x, size.y);
        for (size_t i = 0; i < shot.pixels.size(); ++i)
            shot.pixels[i] =
                glm::vec4(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2], 255.0f) / 255.0f;
        std::string path = std::move(windowShot_);
        windowShot_.clear();
        writeImage(shot, path);
        std::printf("%s\n", std::filesystem::absolute(path).string().c_str());
        std::fflush(stdout);
    }

    /// S / F12: numbered beside --screenshot (or brickray-view-N.png), never overwriting.
    std::string nextScreenshotPath() {
        std::filesystem::path base =
            options_.screenshot.empty() ? "brickray-view.png" : options_.screenshot;
        for (;;) {
            std::filesystem::path p =
                base.parent_path() / (base.stem().string() + "-" + std::to_string(++shotCount_) +
                                      base.extension().string());
            if (!std::filesystem::exists(p)) return p.string();
        }
    }

    void checkGlErrors() {
        if (!options_.debugGl) return;
        std::vector<std::string> errors = window_.context->takeDebugErrors();
        if (!errors.empty()) throw GlError("OpenGL error: " + errors.front());
    }

    Window::Impl& window_;
    ViewVolume& volume_;
    ViewerSettings settings_;
    const ViewerOptions& options_;
    OrbitCamera camera_;
    GpuRaycaster raycaster_;
    PanelState panel_;
    HudInfo hud_;
    gl::Texture texture_;
    Image image_;
    uint64_t version_ = 1, renderedVersion_ = 0;
    double lastChangeSeconds_ = -1.0;
    glm::ivec2 windowSize_{0};
    bool renderedFull_ = false, viewDragging_ = false;
    size_t nextAction_ = 0;
    int waitedFrames_ = 0, shotCount_ = 0;
    std::string windowShot_;
};

}  // namespace

int runViewer(Window& window, ViewVolume& volume, ViewerSettings settings,
              const ViewerOptions& options) {
    ViewerLoop loop(window.impl(), volume, std::move(settings), options);
    return loop.run();
}

}  // namespace brickray::viewer
