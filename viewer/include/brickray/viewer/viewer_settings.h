/// @file viewer_settings.h
/// Everything the viewer's panel edits, in one struct: what a frame is asked to be (the ray
/// caster's RenderSettings) plus the viewer's own choices (which transfer function is active,
/// progressive refinement, the residency budget).
#pragma once

#include <cstddef>

#include <brickray/raycast/render_settings.h>

namespace brickray::viewer {

struct ViewerSettings {
    /// Mode, method, step, region size, iso value and both transfer functions. width/height are
    /// set per frame from the window and the refinement level.
    RenderSettings render;
    /// The 2D function the panel edits; render.transferFunction2D holds it while use2D is on.
    TransferFunction2D transferFunction2D;
    bool use2D = false;
    glm::vec3 background{0.08f, 0.08f, 0.1f};
    /// Progressive refinement: while the view is being dragged (or after any change), frames are
    /// rendered at 1/coarseScale of the window's resolution, then once at full resolution.
    int coarseScale = 4;

    // Residency, handed to ViewVolume::update() every frame: a streamed .brk file (brickray view
    // FILE.brk --gpu-budget MiB) lives within them; an all-resident volume ignores them.
    size_t gpuBudgetBytes = size_t(2) << 30;  ///< GPU memory everything of the view may use
    /// Levels of detail added to the screen-space choice (> 0: coarser; the residency
    /// manager's factor is 2^lodBias).
    double lodBias = 0.0;
};

}  // namespace brickray::viewer
