// brickray view: loads the volume as `render` does (render_inputs.h), opens the viewer's window
// and hands the volume to it through the one ViewVolume it renders from. Today that is every
// brick resident (makeResidentVolume); the residency manager's streaming volume replaces it here.
#include <filesystem>
#include <memory>
#include <string>

#include <brickray/bricking/brk_file.h>
#include <brickray/core/error.h>
#include <brickray/viewer/viewer.h>

#include "commands.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

/// The shared options (volume, tf, step, method, mode, iso, region, brick size, background, LOD
/// bias) and the viewer's own.
struct ViewOptions : RenderInputOptions {
    std::string size = "1280x800";
    std::string screenshot, script;
    int coarse = 4;
    double budgetMiB = 2048.0;
    bool debugGl = false;
    bool noUi = false;
};

viewer::ViewerSettings settingsFrom(const ViewOptions& o) {
    viewer::ViewerSettings s;
    applyRenderInputs(o, s.render);
    validate(s.render);
    s.background = parseColor(o.background);
    if (o.coarse < 1)
        throw InputError("--coarse " + std::to_string(o.coarse) + ": expected 1 or more");
    s.coarseScale = o.coarse;
    if (!(o.budgetMiB > 0.0)) throw InputError("--gpu-budget: expected MiB > 0");
    s.gpuBudgetBytes = size_t(o.budgetMiB * double(1 << 20));
    lodFactor(o.lodBias);  // checks the range; the viewer keeps the bias in levels
    s.lodBias = o.lodBias;
    return s;
}

int run(const ViewOptions& o) {
    // Everything that can be wrong with the input is found before a window opens.
    viewer::ViewerOptions options;
    options.windowSize = parseSize(o.size);
    options.screenshot = o.screenshot;
    options.debugGl = o.debugGl;
    options.showUi = !o.noUi;
    if (!o.script.empty()) options.script = viewer::readScript(o.script);
    viewer::ViewerSettings settings = settingsFrom(o);
    if (std::filesystem::path(o.volume).extension() == ".brk") {
        // A .brk file streams under --gpu-budget at the level of detail the view needs.
        BrkFile(o.volume);  // a bad file is reported before a window opens
        viewer::Window window(options);
        std::unique_ptr<viewer::ViewVolume> volume =
            viewer::makeStreamingVolume(o.volume, options.windowSize);
        return viewer::runViewer(window, *volume, std::move(settings), options);
    }
    LoadedVolume loaded = loadVolumeForRegion(o.volume, o.brickSize, o.region, o.readerOptions());

    viewer::Window window(options);
    std::unique_ptr<viewer::ViewVolume> volume =
        viewer::makeResidentVolume(std::move(loaded.bricked), std::move(loaded.regions));
    return viewer::runViewer(window, *volume, std::move(settings), options);
}

}  // namespace

Command addViewCommand(CLI::App& app) {
    auto o = std::make_shared<ViewOptions>();
    CLI::App* cmd = app.add_subcommand("view", "Interactive viewer (a window; xvfb-run for none)");
    cmd->add_option("volume", o->volume, "FILE.brk, a volume file, or gen:NAME[:SIZE]")
        ->capture_default_str();
    cmd->add_option("--volume", o->volume, "the same, as an option (as for render)");
    addRenderInputOptions(*cmd, *o);
    cmd->add_option("--size", o->size, "window size WxH")->capture_default_str();
    cmd->add_option("--screenshot", o->screenshot,
                    "PNG of the rendered volume, written when the script ends (without --script: "
                    "once the first frame is final, then exit); S/F12 number files beside it");
    cmd->add_option("--script", o->script, "JSON actions run one per frame; exit 0 after the last");
    cmd->add_option("--background", o->background, "background colour R,G,B")
        ->capture_default_str();
    cmd->add_option("--coarse", o->coarse, "resolution divisor of frames while the view changes")
        ->capture_default_str();
    cmd->add_option("--gpu-budget", o->budgetMiB,
                    "GPU memory budget in MiB for a streamed .brk file (pool, page tables, skip "
                    "maps, frame buffers)")
        ->capture_default_str();
    cmd->add_flag("--no-ui", o->noUi,
                  "hide the panel and the HUD: the window shows the volume image alone");
    cmd->add_flag("--debug-gl", o->debugGl, "a GL debug context; any GL error ends the viewer");
    return [o] { return run(*o); };
}

}  // namespace brickray::tools
