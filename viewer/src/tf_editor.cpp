// Editors draw with ImGui's draw list on an invisible button: x is the transfer-function
// coordinate [0,1], histograms are mapped onto it through the function's data range, so a
// preset with its own "@LO,HI" range still lines up with the data.
#include "tf_editor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>

#include <imgui.h>
#include <imgui_stdlib.h>
#include <nlohmann/json.hpp>

#include <brickray/core/atomic_file.h>
#include <brickray/core/error.h>
#include <brickray/raycast/render_settings.h>

namespace brickray::viewer {
namespace {

constexpr float kPickRadius = 6.0f;

ImU32 rgba(glm::dvec3 c, float a = 1.0f) {
    return ImGui::ColorConvertFloat4ToU32(ImVec4(float(c.r), float(c.g), float(c.b), a));
}

/// Canvas position <-> (x, y) in [0,1]^2 with y up.
struct Canvas {
    ImVec2 origin, size;
    ImVec2 toScreen(double x, double y) const {
        return {origin.x + float(x) * size.x, origin.y + (1.0f - float(y)) * size.y};
    }
    glm::dvec2 fromScreen(ImVec2 p) const {
        return {std::clamp((p.x - origin.x) / size.x, 0.0f, 1.0f),
                std::clamp(1.0f - (p.y - origin.y) / size.y, 0.0f, 1.0f)};
    }
};

/// An invisible button filling the width, `height` tall; returns its canvas.
Canvas beginCanvas(const char* id, float height) {
    Canvas c{ImGui::GetCursorScreenPos(),
             ImVec2(std::max(ImGui::GetContentRegionAvail().x, 64.0f), height)};
    ImGui::InvisibleButton(id, c.size,
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
    ImGui::GetWindowDrawList()->AddRectFilled(
        c.origin, ImVec2(c.origin.x + c.size.x, c.origin.y + c.size.y), IM_COL32(25, 25, 30, 255));
    return c;
}

/// Where histogram bin i's edges fall in transfer-function coordinates.
glm::dvec2 binSpan(int i, int bins, const VolumeDesc& desc, glm::dvec2 range) {
    double spread = desc.valueMax > desc.valueMin ? desc.valueMax - desc.valueMin : 1.0;
    double v0 = desc.valueMin + spread * i / bins, v1 = desc.valueMin + spread * (i + 1) / bins;
    return {(v0 - range.x) / (range.y - range.x), (v1 - range.x) / (range.y - range.x)};
}

double logHeight(uint64_t count, uint64_t maxCount) {
    return maxCount ? std::log1p(double(count)) / std::log1p(double(maxCount)) : 0.0;
}

void drawValueHistogram(const Canvas& c, const VolumeDesc& desc, const VolumeHistograms& h,
                        glm::dvec2 range) {
    ImDrawList* draw = ImGui::GetWindowDrawList();
    uint64_t maxCount = *std::max_element(h.values.begin(), h.values.end());
    for (int i = 0; i < VolumeHistograms::kValueBins; ++i) {
        glm::dvec2 span = binSpan(i, VolumeHistograms::kValueBins, desc, range);
        double y = logHeight(h.values[size_t(i)], maxCount);
        draw->AddRectFilled(c.toScreen(std::clamp(span.x, 0.0, 1.0), y),
                            c.toScreen(std::clamp(span.y, 0.0, 1.0), 0.0),
                            IM_COL32(90, 90, 110, 255));
    }
}

int pickPoint(const std::vector<ImVec2>& points) {
    ImVec2 m = ImGui::GetIO().MousePos;
    for (size_t i = 0; i < points.size(); ++i)
        if (std::hypot(points[i].x - m.x, points[i].y - m.y) <= kPickRadius) return int(i);
    return -1;
}

/// Clicks and drags on the last item over points sorted by x (opacity points, colour stops):
/// a left click picks point `hit` or, off every point, inserts make() in order; a right click
/// removes `hit` (one point always stays); a drag moves the picked point with move(point, x),
/// x kept between its neighbours so that the list stays sorted. Returns true on a change.
template <typename Point, typename Make, typename Move>
bool editSortedPoints(std::vector<Point>& points, int hit, double mouseX, int& selected,
                      int& dragging, Make&& make, Move&& move) {
    bool changed = false;
    if (ImGui::IsItemClicked(ImGuiMouseButton_Left)) {
        if (hit < 0) {
            auto at = std::lower_bound(points.begin(), points.end(), mouseX,
                                       [](const Point& p, double x) { return p.x < x; });
            hit = int(points.insert(at, make()) - points.begin());
            changed = true;
        }
        selected = dragging = hit;
    }
    if (ImGui::IsItemClicked(ImGuiMouseButton_Right) && hit >= 0 && points.size() > 1) {
        points.erase(points.begin() + hit);
        selected = dragging = -1;
        changed = true;
    }
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) dragging = -1;
    if (dragging >= 0 && dragging < int(points.size()) && ImGui::IsItemActive()) {
        size_t d = size_t(dragging);
        double lo = d > 0 ? points[d - 1].x : 0.0;
        double hi = d + 1 < points.size() ? points[d + 1].x : 1.0;
        changed |= move(points[d], std::clamp(mouseX, lo, hi));
    }
    return changed;
}

bool editOpacityCurve(TransferFunction& tf, const Canvas& c, TfEditorState& s) {
    ImDrawList* draw = ImGui::GetWindowDrawList();
    std::vector<ImVec2> pts;
    for (const OpacityPoint& p : tf.opacities) pts.push_back(c.toScreen(p.x, p.alpha));
    draw->AddPolyline(pts.data(), int(pts.size()), IM_COL32(240, 200, 80, 255), 0, 2.0f);
    for (size_t i = 0; i < pts.size(); ++i)
        draw->AddCircleFilled(pts[i], int(i) == s.selectedOpacity ? 5.0f : 4.0f,
                              int(i) == s.selectedOpacity ? IM_COL32(255, 255, 255, 255)
                                                          : IM_COL32(240, 200, 80, 255));
    glm::dvec2 m = c.fromScreen(ImGui::GetIO().MousePos);
    return editSortedPoints(
        tf.opacities, pickPoint(pts), m.x, s.selectedOpacity, s.draggingOpacity,
        [&] {
            return OpacityPoint{m.x, m.y};
        },
        [&](OpacityPoint& p, double x) {
            bool moved = p.x != x || p.alpha != m.y;
            p = {x, m.y};
            return moved;
        });
}

bool editColorStops(TransferFunction& tf, TfEditorState& s) {
    Canvas c = beginCanvas("##colors", 18.0f);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const int segments = 64;
    for (int i = 0; i < segments; ++i) {
        double x0 = double(i) / segments, x1 = double(i + 1) / segments;
        draw->AddRectFilledMultiColor(c.toScreen(x0, 1.0), c.toScreen(x1, 0.0),
                                      rgba(tf.evaluate(x0)), rgba(tf.evaluate(x1)),
                                      rgba(tf.evaluate(x1)), rgba(tf.evaluate(x0)));
    }
    std::vector<ImVec2> marks;
    for (size_t i = 0; i < tf.colors.size(); ++i) {
        ImVec2 p = c.toScreen(tf.colors[i].x, 0.5);
        marks.push_back(p);
        bool selected = int(i) == s.selectedColor;
        draw->AddRect(ImVec2(p.x - 3, c.origin.y), ImVec2(p.x + 3, c.origin.y + c.size.y),
                      selected ? IM_COL32(255, 255, 255, 255) : IM_COL32(0, 0, 0, 255), 0.0f, 0,
                      2.0f);
    }
    double mx = c.fromScreen(ImGui::GetIO().MousePos).x;
    int hit = -1;
    for (size_t i = 0; i < marks.size(); ++i)
        if (std::abs(marks[i].x - ImGui::GetIO().MousePos.x) <= kPickRadius) hit = int(i);
    bool changed = editSortedPoints(
        tf.colors, hit, mx, s.selectedColor, s.draggingColor,
        [&] {
            return ColorPoint{mx, glm::dvec3(tf.evaluate(mx))};
        },
        [&](ColorPoint& p, double x) {
            bool moved = p.x != x;
            p.x = x;
            return moved;
        });
    if (s.selectedColor >= 0 && s.selectedColor < int(tf.colors.size())) {
        glm::dvec3& rgb = tf.colors[size_t(s.selectedColor)].rgb;
        float col[3] = {float(rgb.r), float(rgb.g), float(rgb.b)};
        if (ImGui::ColorEdit3("stop colour", col)) {
            rgb = glm::dvec3(col[0], col[1], col[2]);
            changed = true;
        }
    }
    return changed;
}

bool presetControls(TransferFunction& tf, TfEditorState& s) {
    bool changed = false;
    static const char* kBuiltIns[] = {"default", "bone", "vessels", "ramp:0.2:0.8", "band:0.4:0.6"};
    if (ImGui::BeginCombo("built-in", "choose...")) {
        for (const char* name : kBuiltIns)
            if (ImGui::Selectable(name)) {
                tf = TransferFunction::parse(name);
                changed = true;
            }
        ImGui::EndCombo();
    }
    ImGui::InputText("preset", &s.presetPath);
    try {
        if (ImGui::Button("load")) {
            tf = TransferFunction::parse(s.presetPath);  // a .json preset or any inline spec
            changed = true;
            s.message = "loaded " + s.presetPath;
        }
        ImGui::SameLine();
        if (ImGui::Button("save ParaView JSON")) {
            tf.writeParaViewPreset(s.presetPath,
                                   std::filesystem::path(s.presetPath).stem().string());
            s.message = "saved " + s.presetPath;
        }
    } catch (const Error& e) {
        s.message = e.what();
    }
    return changed;
}

/// The value x gradient histogram as a grey image, top row = largest gradient.
gl::Texture histogramImage(const VolumeHistograms& h) {
    const int w = VolumeHistograms::kValueBins, rows = VolumeHistograms::kGradientBins;
    uint64_t maxCount = 0;
    for (size_t i = 0; i < h.valueGradient.size(); ++i)
        maxCount = std::max(maxCount, h.valueGradient[i]);
    std::vector<glm::vec4> pixels(size_t(w) * size_t(rows));
    for (int r = 0; r < rows; ++r)
        for (int v = 0; v < w; ++v) {
            float g = float(
                logHeight(h.valueGradient[size_t(rows - 1 - r) * size_t(w) + size_t(v)], maxCount));
            pixels[size_t(r) * size_t(w) + size_t(v)] =
                glm::vec4(0.15f + 0.7f * g, 0.15f + 0.7f * g, 0.2f + 0.7f * g, 1.0f);
        }
    gl::Texture t(glm::ivec3(w, rows, 0), gl::Format::RGBA32F, true);
    t.upload(glm::ivec3(0), glm::ivec3(w, rows, 1), pixels.data());
    return t;
}

/// A widget's rectangle in canvas coordinates (gradient over [0, gradientMax], clamped to the top).
struct Rect {
    glm::dvec2 lo, hi;
};
Rect widgetRect(const Tf2dWidget& w, double gradientMax) {
    return {{w.value.x, std::min(w.gradient.x / gradientMax, 1.0)},
            {w.value.y, std::min(w.gradient.y / gradientMax, 1.0)}};
}

int pickWidget(const TransferFunction2D& tf, glm::dvec2 m, double gradientMax) {
    for (int i = int(tf.widgets.size()) - 1; i >= 0; --i) {
        Rect r = widgetRect(tf.widgets[size_t(i)], gradientMax);
        if (m.x >= r.lo.x && m.x <= r.hi.x && m.y >= r.lo.y && m.y <= r.hi.y) return i;
    }
    return -1;
}

bool dragWidget(TransferFunction2D& tf, const Canvas& c, TfEditorState& s, double gradientMax) {
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) s.movingWidget = s.resizingWidget = false;
    if (s.selectedWidget < 0 || !ImGui::IsItemActive() || !(s.movingWidget || s.resizingWidget))
        return false;
    ImVec2 d = ImGui::GetIO().MouseDelta;
    if (d.x == 0.0f && d.y == 0.0f) return false;
    glm::dvec2 delta(d.x / c.size.x, -d.y / c.size.y * gradientMax);
    Tf2dWidget& w = tf.widgets[size_t(s.selectedWidget)];
    if (s.resizingWidget) {
        w.value.y = std::clamp(w.value.y + delta.x, w.value.x + 1e-3, 1.0);
        if (std::isfinite(w.gradient.y))
            w.gradient.y = std::max(w.gradient.y + delta.y, w.gradient.x);
        return true;
    }
    double width = w.value.y - w.value.x;
    w.value.x = std::clamp(w.value.x + delta.x, 0.0, 1.0 - width);
    w.value.y = w.value.x + width;
    double moved = std::max(w.gradient.x + delta.y, 0.0) - w.gradient.x;
    w.gradient.x += moved;
    if (std::isfinite(w.gradient.y)) w.gradient.y += moved;
    return true;
}

bool editWidgets(TransferFunction2D& tf, const Canvas& c, TfEditorState& s, double gradientMax) {
    ImDrawList* draw = ImGui::GetWindowDrawList();
    for (size_t i = 0; i < tf.widgets.size(); ++i) {
        const Tf2dWidget& w = tf.widgets[i];
        Rect r = widgetRect(w, gradientMax);
        ImVec2 a = c.toScreen(r.lo.x, r.hi.y), b = c.toScreen(r.hi.x, r.lo.y);
        draw->AddRectFilled(a, b, rgba(w.color, 0.25f + 0.5f * float(std::min(w.opacity, 1.0))));
        bool selected = int(i) == s.selectedWidget;
        draw->AddRect(a, b, selected ? IM_COL32(255, 255, 255, 255) : IM_COL32(200, 200, 200, 160),
                      0.0f, 0, selected ? 2.0f : 1.0f);
        if (selected)
            draw->AddRectFilled(ImVec2(b.x - 4, a.y), ImVec2(b.x + 4, a.y + 8),
                                IM_COL32(255, 255, 255, 255));
    }
    bool changed = false;
    ImVec2 mouse = ImGui::GetIO().MousePos;
    glm::dvec2 m = c.fromScreen(mouse);
    if (ImGui::IsItemClicked(ImGuiMouseButton_Left)) {
        s.movingWidget = s.resizingWidget = false;
        if (s.selectedWidget >= 0 && s.selectedWidget < int(tf.widgets.size())) {
            Rect r = widgetRect(tf.widgets[size_t(s.selectedWidget)], gradientMax);
            ImVec2 corner = c.toScreen(r.hi.x, r.hi.y);
            s.resizingWidget =
                std::hypot(corner.x - mouse.x, corner.y - mouse.y) <= 2 * kPickRadius;
        }
        if (!s.resizingWidget) {
            s.selectedWidget = pickWidget(tf, m, gradientMax);
            if (s.selectedWidget < 0) {  // a click on empty space adds a widget there
                Tf2dWidget w;
                w.value = {std::clamp(m.x - 0.05, 0.0, 0.9),
                           std::clamp(m.x - 0.05, 0.0, 0.9) + 0.1};
                w.gradient = {m.y * gradientMax, (m.y + 0.3) * gradientMax};
                w.color = {1.0, 0.8, 0.6};
                w.opacity = 0.3;
                tf.widgets.push_back(w);
                s.selectedWidget = int(tf.widgets.size()) - 1;
                changed = true;
            }
            s.movingWidget = true;
        }
    }
    if (ImGui::IsItemClicked(ImGuiMouseButton_Right)) {
        int hit = pickWidget(tf, m, gradientMax);
        if (hit >= 0) {
            tf.widgets.erase(tf.widgets.begin() + hit);
            s.selectedWidget = -1;
            changed = true;
        }
    }
    return dragWidget(tf, c, s, gradientMax) || changed;
}

bool widgetControls(TransferFunction2D& tf, TfEditorState& s) {
    if (s.selectedWidget < 0 || s.selectedWidget >= int(tf.widgets.size())) return false;
    Tf2dWidget& w = tf.widgets[size_t(s.selectedWidget)];
    bool changed = false;
    float value[2] = {float(w.value.x), float(w.value.y)};
    if (ImGui::DragFloatRange2("value", &value[0], &value[1], 0.002f, 0.0f, 1.0f)) {
        w.value = {value[0], std::max(value[1], value[0] + 1e-3f)};
        changed = true;
    }
    bool unbounded = !std::isfinite(w.gradient.y);
    float gradient[2] = {float(w.gradient.x),
                         unbounded ? float(w.gradient.x) : float(w.gradient.y)};
    if (ImGui::DragFloat2("gradient", gradient, 0.01f * float(std::max(w.gradient.x, 1.0)), 0.0f,
                          1e30f)) {
        w.gradient.x = std::max(gradient[0], 0.0f);
        if (!unbounded) w.gradient.y = std::max(double(gradient[1]), w.gradient.x);
        changed = true;
    }
    ImGui::SameLine();
    if (ImGui::Checkbox("to the top", &unbounded)) {
        w.gradient.y = unbounded ? std::numeric_limits<double>::infinity() : w.gradient.x + 1.0;
        changed = true;
    }
    float col[3] = {float(w.color.r), float(w.color.g), float(w.color.b)};
    if (ImGui::ColorEdit3("colour", col)) {
        w.color = {col[0], col[1], col[2]};
        changed = true;
    }
    float opacity = float(w.opacity);
    if (ImGui::SliderFloat("opacity", &opacity, 0.0f, 1.0f, "%.3f", ImGuiSliderFlags_Logarithmic)) {
        w.opacity = opacity;
        changed = true;
    }
    return changed;
}

bool fileControls2D(TransferFunction2D& tf, TfEditorState& s) {
    bool changed = false;
    ImGui::InputText("2D file", &s.tf2dPath);
    try {
        if (ImGui::Button("load##2d")) {
            tf = TransferFunction2D::readJson(s.tf2dPath);
            s.selectedWidget = -1;
            changed = true;
            s.message = "loaded " + s.tf2dPath;
        }
        ImGui::SameLine();
        if (ImGui::Button("save##2d")) {
            writeTransferFunction2D(tf, s.tf2dPath);
            s.message = "saved " + s.tf2dPath;
        }
    } catch (const Error& e) {
        s.message = e.what();
    }
    return changed;
}

}  // namespace

bool editTransferFunction1D(TransferFunction& tf, const VolumeDesc& desc,
                            const VolumeHistograms& histograms, TfEditorState& state) {
    glm::dvec2 range = transferRange(tf, desc);
    Canvas c = beginCanvas("##opacity", 130.0f);
    drawValueHistogram(c, desc, histograms, range);
    bool changed = editOpacityCurve(tf, c, state);
    ImGui::TextDisabled("left: add/drag point, right: remove; data %.4g .. %.4g", range.x, range.y);
    changed |= editColorStops(tf, state);
    changed |= presetControls(tf, state);
    return changed;
}

Tf2dWidget defaultWidget(const VolumeHistograms& histograms) {
    Tf2dWidget w;
    w.value = {0.3, 1.0};
    w.gradient = {0.05 * histograms.gradientMax, std::numeric_limits<double>::infinity()};
    w.color = {1.0, 0.85, 0.7};
    w.opacity = 0.2;
    return w;
}

bool editTransferFunction2D(TransferFunction2D& tf, const VolumeDesc& desc,
                            const VolumeHistograms& histograms, TfEditorState& state) {
    if (!state.histogram2D) state.histogram2D = histogramImage(histograms);
    glm::dvec2 range = transferRange2D(tf, desc);
    Canvas c = beginCanvas("##tf2d", 150.0f);
    ImDrawList* draw = ImGui::GetWindowDrawList();
    double x0 = binSpan(0, 1, desc, range).x, x1 = binSpan(0, 1, desc, range).y;
    draw->PushClipRect(c.origin, ImVec2(c.origin.x + c.size.x, c.origin.y + c.size.y), true);
    draw->AddImage(reinterpret_cast<ImTextureID>(intptr_t(state.histogram2D.name())),
                   c.toScreen(x0, 1.0), c.toScreen(x1, 0.0));
    bool changed = editWidgets(tf, c, state, histograms.gradientMax);
    draw->PopClipRect();
    ImGui::TextDisabled(
        "value x |gradient| (0 .. %.4g per voxel); left: add/move, corner: resize, right: remove",
        histograms.gradientMax);
    changed |= widgetControls(tf, state);
    changed |= fileControls2D(tf, state);
    return changed;
}

void writeTransferFunction2D(const TransferFunction2D& tf, const std::string& path) {
    nlohmann::json doc;
    doc["widgets"] = nlohmann::json::array();
    for (const Tf2dWidget& w : tf.widgets) {
        nlohmann::json j = {{"value", {w.value.x, w.value.y}},
                            {"color", {w.color.r, w.color.g, w.color.b}},
                            {"opacity", w.opacity}};
        if (std::isfinite(w.gradient.y))
            j["gradient"] = {w.gradient.x, w.gradient.y};
        else if (w.gradient.x > 0.0)
            j["gradient"] = {w.gradient.x, 1e30};
        doc["widgets"].push_back(j);
    }
    if (tf.hasRange()) doc["range"] = {tf.rangeLo, tf.rangeHi};
    if (tf.gradientMax > 0.0) doc["gradientMax"] = tf.gradientMax;
    writeFileAtomically(path, doc.dump(2) + "\n");
}

}  // namespace brickray::viewer
