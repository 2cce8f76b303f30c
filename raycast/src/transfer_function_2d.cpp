/// @file transfer_function_2d.cpp
/// Reading, sampling and lookup of 2D transfer functions. The table is sampled at entry
/// centres of a regular grid, so a widget edge between two entries becomes a linear ramp under
/// the bilinear lookup, exactly as a 1D table's step does.
#include <brickray/raycast/transfer_function_2d.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include <br_shared.h>
#include <brickray/core/error.h>
#include <brickray/core/json_file.h>

namespace brickray {

// The table's size is the shader's (br_shared.h); the public header cannot include it.
static_assert(TransferFunction2D::kValues == shared::BR_TF2D_VALUES &&
                  TransferFunction2D::kGradients == shared::BR_TF2D_GRADIENTS,
              "the 2D table's size differs from the shader's");
namespace {

using json = nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
    throw InputError(path + ": " + what);
}

/// A JSON array of exactly n finite numbers.
std::vector<double> numbers(const json& j, size_t n, const std::string& path,
                            const std::string& what) {
    if (!j.is_array() || j.size() != n)
        fail(path, what + ": expected an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (const json& e : j) {
        if (!e.is_number() || !std::isfinite(e.get<double>()))
            fail(path, what + ": expected finite numbers");
        out.push_back(e.get<double>());
    }
    return out;
}

glm::dvec2 interval(const json& j, const std::string& path, const std::string& what) {
    std::vector<double> v = numbers(j, 2, path, what);
    if (!(v[0] <= v[1])) fail(path, what + ": expected [lo, hi] with lo <= hi");
    return {v[0], v[1]};
}

Tf2dWidget readWidget(const json& w, const std::string& path, size_t index) {
    std::string what = "widget " + std::to_string(index);
    if (!w.is_object()) fail(path, what + ": expected an object");
    for (const char* key : {"value", "color", "opacity"})
        if (!w.contains(key)) fail(path, what + ": missing \"" + key + "\"");
    Tf2dWidget out;
    out.value = interval(w["value"], path, what + " \"value\"");
    if (w.contains("gradient"))
        out.gradient = interval(w["gradient"], path, what + " \"gradient\"");
    std::vector<double> c = numbers(w["color"], 3, path, what + " \"color\"");
    out.color = {c[0], c[1], c[2]};
    if (!w["opacity"].is_number()) fail(path, what + " \"opacity\": expected a number");
    out.opacity = w["opacity"].get<double>();
    if (!(out.opacity >= 0.0 && out.opacity <= 1.0))
        fail(path, what + " \"opacity\": expected a number in [0,1]");
    return out;
}

/// Colour and opacity of the widgets at (c, g): largest opacity, opacity-weighted colour.
glm::vec4 combine(const std::vector<Tf2dWidget>& widgets, double c, double g) {
    double alpha = 0.0, weight = 0.0;
    glm::dvec3 rgb(0.0);
    for (const Tf2dWidget& w : widgets) {
        if (c < w.value.x || c > w.value.y || g < w.gradient.x || g > w.gradient.y) continue;
        alpha = std::max(alpha, w.opacity);
        weight += w.opacity;
        rgb += w.opacity * w.color;
    }
    if (weight > 0.0) rgb /= weight;
    return glm::vec4(glm::vec3(rgb), float(alpha));
}

}  // namespace

TransferFunction2D TransferFunction2D::readJson(const std::string& path) {
    const json doc = readJsonFile(path, "2D transfer function");
    if (!doc.is_object()) fail(path, "expected an object with \"widgets\"");
    if (!doc.contains("widgets") || !doc["widgets"].is_array())
        fail(path, "missing \"widgets\" array");
    TransferFunction2D tf;
    for (const json& w : doc["widgets"])
        tf.widgets.push_back(readWidget(w, path, tf.widgets.size()));
    if (doc.contains("range")) {
        glm::dvec2 r = interval(doc["range"], path, "\"range\"");
        if (!(r.x < r.y)) fail(path, "\"range\": expected lo < hi");
        tf.rangeLo = r.x, tf.rangeHi = r.y;
    }
    if (doc.contains("gradientMax")) {
        const json& g = doc["gradientMax"];
        if (!g.is_number() || !(g.get<double>() > 0.0) || !std::isfinite(g.get<double>()))
            fail(path, "\"gradientMax\": expected a positive number");
        tf.gradientMax = g.get<double>();
    }
    return tf;
}

std::vector<glm::vec4> TransferFunction2D::sampleTable(double gradientMaxUsed) const {
    std::vector<glm::vec4> table(size_t(kValues) * size_t(kGradients));
    for (int j = 0; j < kGradients; ++j)
        for (int i = 0; i < kValues; ++i)
            table[size_t(j) * kValues + size_t(i)] = combine(
                widgets, double(i) / (kValues - 1), double(j) / (kGradients - 1) * gradientMaxUsed);
    return table;
}

glm::dvec2 transferRange2D(const TransferFunction2D& tf, const VolumeDesc& volume) {
    if (tf.hasRange()) return {tf.rangeLo, tf.rangeHi};
    double lo = volume.valueMin, hi = volume.valueMax;
    if (!(hi > lo)) return {lo - 0.5, lo + 0.5};
    return {lo, hi};
}

double gradientMax2D(const TransferFunction2D& tf, const VolumeDesc& volume) {
    if (tf.gradientMax > 0.0) return tf.gradientMax;
    glm::dvec2 r = transferRange2D(tf, volume);
    return r.y - r.x;
}

glm::dvec4 lookupTable2D(const std::vector<glm::dvec4>& table, double c, double g) {
    const int V = TransferFunction2D::kValues, G = TransferFunction2D::kGradients;
    double x = std::clamp(c, 0.0, 1.0) * (V - 1), y = std::clamp(g, 0.0, 1.0) * (G - 1);
    int i = std::min(int(x), V - 2), j = std::min(int(y), G - 2);
    double fx = x - i, fy = y - j;
    size_t row0 = size_t(j) * size_t(V) + size_t(i), row1 = row0 + size_t(V);
    glm::dvec4 lo = table[row0] * (1.0 - fx) + table[row0 + 1] * fx;
    glm::dvec4 hi = table[row1] * (1.0 - fx) + table[row1 + 1] * fx;
    return lo * (1.0 - fy) + hi * fy;
}

std::vector<uint32_t> alphaSummedArea(const std::vector<glm::vec4>& table) {
    const size_t V = TransferFunction2D::kValues, G = TransferFunction2D::kGradients, W = V + 1;
    BR_CHECK_EQ(table.size(), V * G);
    std::vector<uint32_t> sat(W * (G + 1), 0);
    for (size_t j = 0; j < G; ++j)
        for (size_t i = 0; i < V; ++i)
            sat[(j + 1) * W + i + 1] = (table[j * V + i].a > 0.0f ? 1u : 0u) + sat[j * W + i + 1] +
                                       sat[(j + 1) * W + i] - sat[j * W + i];
    return sat;
}

}  // namespace brickray
