/// @file script.h
/// Viewer scripts: a JSON list of actions the viewer executes one per frame, so that it runs
/// without a person (tests, figures). `{"actions":[{"orbit":[daz,del]},{"zoom":1.2},
/// {"pan":[dx,dy]},{"tf":"ramp:0.2:0.8"},{"mode":"iso","iso":100},{"method":"chebyshev"},
/// {"wait":"final"},{"screenshot":"a.png"}]}`; see README's `brickray view` for every key.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/raycast/render_settings.h>

namespace brickray::viewer {

/// One action; the keys an action object may hold (several may share one object, applied in
/// this order).
struct ScriptAction {
    std::optional<glm::dvec2> orbit;  ///< degrees of azimuth, elevation
    std::optional<double> zoom;       ///< factor (> 1 comes closer)
    std::optional<glm::dvec2> pan;    ///< fractions of the image height
    bool reset = false, fit = false;
    /// TransferFunction::parse spec (1D; turns 2D off); a relative .json preset path is made
    /// relative to the script's folder when read.
    std::optional<std::string> tf;
    /// TransferFunction2D JSON file (turns 2D on), resolved beside the script like `tf`.
    std::optional<std::string> tf2d;
    std::optional<RenderMode> mode;
    std::optional<double> iso;  ///< data units
    std::optional<SkipMethod> method;
    std::optional<double> step;  ///< voxels
    std::optional<int> region;   ///< 4, 8, 16
    /// "final": hold the script until the displayed frame is final; a number: that many frames.
    bool waitFinal = false;
    int waitFrames = 0;
    std::optional<std::string> screenshot;  ///< PNG of the rendered volume image (path as given)
    bool screenshotWindow = false;          ///< with "window": true, the whole window instead
};

struct Script {
    std::string path;
    std::vector<ScriptAction> actions;
};

/// Reads and checks a script; every error is an InputError "FILE: action N: message" (or an
/// IoError naming the file when it cannot be read or is not JSON).
Script readScript(const std::string& path);

/// "FILE: action N: " for errors found while running action `index`.
std::string scriptContext(const Script& script, size_t index);

}  // namespace brickray::viewer
