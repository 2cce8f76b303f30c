// Every widget edits ViewerSettings in place and reports a change; the viewer turns a change
// into a coarse frame now and a full one when the view rests. Skip maps follow by themselves:
// GpuRaycaster::render rebuilds them whenever the skip request differs from the last one.
#include "panel.h"

#include <cmath>

#include <imgui.h>

namespace brickray::viewer {
namespace {

constexpr const char* kModes[] = {"dvr", "iso", "mip"};
constexpr const char* kMethods[] = {"none",      "bricks",          "occupancy",
                                    "chebyshev", "chebyshev-aniso", "voxel-classified"};

template <typename Enum, size_t N>
bool enumCombo(const char* label, Enum& value, const char* const (&names)[N]) {
    int index = int(value);
    bool changed = ImGui::Combo(label, &index, names, int(N));
    if (changed) value = Enum(index);
    return changed;
}

bool renderingControls(ViewerSettings& s, ViewVolume& volume) {
    RenderSettings& r = s.render;
    const VolumeDesc& desc = volume.desc();
    bool changed = enumCombo("mode", r.mode, kModes);
    if (r.mode == RenderMode::Iso) {
        float iso = float(r.isoValue);
        if (ImGui::SliderFloat("iso value", &iso, float(desc.valueMin), float(desc.valueMax))) {
            r.isoValue = iso;
            changed = true;
        }
    }
    changed |= enumCombo("skipping", r.method, kMethods);
    float step = float(r.stepVoxels);
    if (ImGui::SliderFloat("step (voxels)", &step, 0.1f, 4.0f, "%.3f",
                           ImGuiSliderFlags_Logarithmic)) {
        r.stepVoxels = step;
        changed = true;
    }
    int brickSize = volume.gpu().layout.brickSize;
    if (ImGui::BeginCombo("region size", std::to_string(r.regionSize).c_str())) {
        for (int n : {4, 8, 16})
            if (brickSize % n == 0 &&
                ImGui::Selectable(std::to_string(n).c_str(), n == r.regionSize)) {
                changed |= n != r.regionSize;
                r.regionSize = n;
            }
        ImGui::EndCombo();
    }
    float ert = float(r.earlyTermination);
    if (ImGui::SliderFloat("early termination", &ert, 0.9f, 1.0f, "%.3f")) {
        r.earlyTermination = ert;
        changed = true;
    }
    changed |= ImGui::Checkbox("shade (dvr)", &r.shade);
    ImGui::SameLine();
    changed |= ImGui::Checkbox("jitter", &r.jitter);
    ImGui::SameLine();
    changed |= ImGui::Checkbox("pre-integrated", &r.preintegrated);
    changed |= ImGui::SliderInt("coarse 1/N", &s.coarseScale, 1, 8);
    changed |= ImGui::ColorEdit3("background", &s.background.x);
    return changed;
}

bool transferFunctionControls(ViewerSettings& s, ViewVolume& volume, PanelState& state) {
    bool changed = false;
    int kind = s.use2D ? 1 : 0;
    changed |= ImGui::RadioButton("1D", &kind, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("2D (value x gradient)", &kind, 1);
    s.use2D = kind == 1;
    if (s.use2D && s.transferFunction2D.widgets.empty())
        s.transferFunction2D.widgets.push_back(defaultWidget(volume.histograms()));
    if (!s.use2D) {
        changed |= editTransferFunction1D(s.render.transferFunction, volume.desc(),
                                          volume.histograms(), state.tf);
    } else {
        if (s.render.mode != RenderMode::Dvr)
            ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1),
                               "2D classifies DVR only; iso and MIP use the 1D function");
        changed |= editTransferFunction2D(s.transferFunction2D, volume.desc(), volume.histograms(),
                                          state.tf);
    }
    if (!state.tf.message.empty()) ImGui::TextWrapped("%s", state.tf.message.c_str());
    return changed;
}

// Handed to ViewVolume::update() every frame: a streamed .brk file gets a new residency manager
// when either changes; an all-resident volume ignores them.
bool residencyControls(ViewerSettings& s) {
    bool changed = false;
    int budgetMiB = int(s.gpuBudgetBytes >> 20);
    if (ImGui::InputInt("GPU budget (MiB)", &budgetMiB, 64, 1024)) {
        s.gpuBudgetBytes = size_t(std::max(budgetMiB, 16)) << 20;
        changed = true;
    }
    float bias = float(s.lodBias);
    if (ImGui::SliderFloat("LOD bias", &bias, -2.0f, 4.0f, "%.2f")) {
        s.lodBias = bias;
        changed = true;
    }
    return changed;
}

}  // namespace

bool drawPanel(ViewerSettings& settings, ViewVolume& volume, PanelState& state) {
    ImGuiViewport* view = ImGui::GetMainViewport();
    float width = std::min(380.0f, view->WorkSize.x * 0.45f);
    ImGui::SetNextWindowPos(ImVec2(view->WorkPos.x + view->WorkSize.x - width, view->WorkPos.y),
                            ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(width, view->WorkSize.y), ImGuiCond_Always);
    ImGui::Begin("brickray", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::TextWrapped("%s", volume.desc().source.c_str());
    ImGui::Text("%d x %d x %d", volume.desc().dims.x, volume.desc().dims.y, volume.desc().dims.z);
    bool changed = false;
    if (ImGui::CollapsingHeader("rendering", ImGuiTreeNodeFlags_DefaultOpen))
        changed |= renderingControls(settings, volume);
    if (ImGui::CollapsingHeader("transfer function", ImGuiTreeNodeFlags_DefaultOpen))
        changed |= transferFunctionControls(settings, volume, state);
    if (ImGui::CollapsingHeader("residency", ImGuiTreeNodeFlags_DefaultOpen))
        changed |= residencyControls(settings);
    if (!state.renderError.empty())
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", state.renderError.c_str());
    ImGui::TextDisabled(
        "drag: orbit (left), pan (right/middle); wheel: zoom\nR reset, F fit, S/F12 screenshot, "
        "Esc quit");
    ImGui::End();
    return changed;
}

void drawHud(const HudInfo& hud) {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Always);
    ImGui::SetNextWindowBgAlpha(0.55f);
    ImGui::Begin("##hud", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoFocusOnAppearing);
    ImGui::Text("frame %.1f ms (%d x %d)", hud.frameMs, hud.imageSize.x, hud.imageSize.y);
    ImGui::Text("samples/ray %.1f", hud.samplesPerRay);
    ImGui::Text("skip-map rebuild %.2f ms", hud.skipmapMs);
    ImGui::Text("resident %zu / %zu bricks, %.1f of %.0f MiB budget", hud.residency.residentBricks,
                hud.residency.dataBricks, double(hud.residency.residentBytes) / double(1 << 20),
                double(hud.budgetBytes) / double(1 << 20));
    ImGui::Text("outstanding requests %zu", hud.residency.outstandingRequests);
    if (hud.final && !hud.residency.coarserReason.empty())
        ImGui::TextColored(ImVec4(1, 0.6f, 0.3f, 1), "converged coarser: %s",
                           hud.residency.coarserReason.c_str());
    else if (hud.final)
        ImGui::TextColored(ImVec4(0.5f, 1, 0.5f, 1), "final");
    else
        ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "refining");
    ImGui::End();
}

}  // namespace brickray::viewer
