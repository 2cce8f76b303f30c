// The viewer's Dear ImGui panel and HUD (private).
#pragma once

#include <string>

#include <brickray/viewer/view_volume.h>
#include <brickray/viewer/viewer_settings.h>

#include "tf_editor.h"

namespace brickray::viewer {

struct PanelState {
    TfEditorState tf;
    std::string renderError;  ///< why the last frame could not be rendered (shown in red)
};

/// What the HUD shows about the last frame.
struct HudInfo {
    double frameMs = 0.0, samplesPerRay = 0.0, skipmapMs = 0.0;
    ResidencyStatus residency;
    size_t budgetBytes = 0;
    bool final = false;
    glm::ivec2 imageSize{0};
};

/// The settings panel on the right; returns true when a setting changed.
bool drawPanel(ViewerSettings& settings, ViewVolume& volume, PanelState& state);
/// The HUD in the top-left corner.
void drawHud(const HudInfo& hud);

}  // namespace brickray::viewer
