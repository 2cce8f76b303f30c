/// @file transfer_function.cpp
/// Parsing, evaluation and ParaView preset I/O of TransferFunction.
///
/// Every function lives on the unit domain: inline forms whose edges fall outside [0,1] are
/// clipped there (keeping the value at the cut), presets are normalised by their own range, and
/// the writer makes the points span [0,1], so a write/read round trip reproduces the points bit
/// for bit. Interpolation uses std::lerp, which returns a exactly when both ends are a; that
/// keeps constant segments (and the writer's padding points) exact.
#include <brickray/core/transfer_function.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>

#include <brickray/core/atomic_file.h>
#include <brickray/core/error.h>
#include <brickray/core/json_file.h>

namespace brickray {
namespace {

using nlohmann::json;

constexpr double kBandEdge = 1.0 / 64.0;
constexpr std::string_view kAcceptedForms =
    "expected a .json preset path, ramp:LO:HI, band:LO:HI, points:x,a;x,a;..., default, bone "
    "or vessels, optionally followed by @LO,HI";

double linearMix(double a, double b, double t) {
    return std::lerp(a, b, t);
}
glm::dvec3 linearMix(glm::dvec3 a, glm::dvec3 b, double t) {
    return {std::lerp(a.x, b.x, t), std::lerp(a.y, b.y, t), std::lerp(a.z, b.z, t)};
}

/// Piecewise-linear interpolation of one member of sorted points; constant beyond the ends.
/// upper_bound makes a step (two points at one x) take its right-hand value at that x.
template <typename Point, typename Value>
Value interpolate(const std::vector<Point>& points, double x, Value Point::*member) {
    auto above = std::upper_bound(points.begin(), points.end(), x,
                                  [](double v, const Point& p) { return v < p.x; });
    if (above == points.begin()) return points.front().*member;
    if (above == points.end()) return points.back().*member;
    const Point& below = *(above - 1);
    return linearMix(below.*member, (*above).*member, (x - below.x) / (above->x - below.x));
}

template <typename Point>
void sortByX(std::vector<Point>& points) {
    std::stable_sort(points.begin(), points.end(),
                     [](const Point& a, const Point& b) { return a.x < b.x; });
}

std::string formatNumber(double value) {
    std::ostringstream os;
    os << value;
    return os.str();
}

// ---- Inline specifications ----------------------------------------------------------------

[[noreturn]] void failSpec(std::string_view spec, const std::string& problem) {
    throw InputError("transfer function '" + std::string(spec) + "': " + problem);
}

std::string_view trim(std::string_view text) {
    const size_t first = text.find_first_not_of(" \t");
    if (first == std::string_view::npos) return {};
    return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

std::vector<std::string_view> split(std::string_view text, char separator) {
    std::vector<std::string_view> parts;
    for (size_t start = 0;;) {
        const size_t end = text.find(separator, start);
        parts.push_back(text.substr(start, end - start));
        if (end == std::string_view::npos) return parts;
        start = end + 1;
    }
}

double parseNumber(std::string_view text, std::string_view spec) {
    text = trim(text);
    double value = 0.0;
    const char* end = text.data() + text.size();
    const auto [stop, ec] = std::from_chars(text.data(), end, value);
    if (ec != std::errc() || stop != end || !std::isfinite(value))
        failSpec(spec, "'" + std::string(text) + "' is not a finite number");
    return value;
}

/// Parses "A<separator>B"; `form` names the expected syntax in the error.
std::pair<double, double> parsePair(std::string_view text, char separator, std::string_view spec,
                                    std::string_view form) {
    const std::vector<std::string_view> parts = split(text, separator);
    if (parts.size() != 2) failSpec(spec, "expected " + std::string(form));
    return {parseNumber(parts[0], spec), parseNumber(parts[1], spec)};
}

/// Restricts a sorted polyline to [0,1], keeping its value at the cuts, so a ramp or band whose
/// edges lie outside the domain still evaluates inside it as written.
std::vector<OpacityPoint> clipToUnit(const std::vector<OpacityPoint>& line) {
    std::vector<OpacityPoint> clipped{{0.0, interpolate(line, 0.0, &OpacityPoint::alpha)}};
    for (const OpacityPoint& p : line)
        if (p.x > 0.0 && p.x < 1.0) clipped.push_back(p);
    clipped.push_back({1.0, interpolate(line, 1.0, &OpacityPoint::alpha)});
    auto same = [](const OpacityPoint& a, const OpacityPoint& b) {
        return a.x == b.x && a.alpha == b.alpha;
    };
    clipped.erase(std::unique(clipped.begin(), clipped.end(), same), clipped.end());
    return clipped;
}

std::vector<OpacityPoint> parseRamp(std::string_view args, std::string_view spec) {
    const auto [lo, hi] = parsePair(args, ':', spec, "ramp:LO:HI");
    if (!(lo < hi)) failSpec(spec, "ramp needs LO < HI");
    return clipToUnit({{lo, 0.0}, {hi, 1.0}});
}

std::vector<OpacityPoint> parseBand(std::string_view args, std::string_view spec) {
    const auto [lo, hi] = parsePair(args, ':', spec, "band:LO:HI");
    if (!(lo <= hi)) failSpec(spec, "band needs LO <= HI");
    return clipToUnit({{lo - kBandEdge, 0.0}, {lo, 1.0}, {hi, 1.0}, {hi + kBandEdge, 0.0}});
}

std::vector<OpacityPoint> parsePoints(std::string_view args, std::string_view spec) {
    std::vector<OpacityPoint> points;
    for (std::string_view item : split(args, ';')) {
        const auto [x, alpha] = parsePair(item, ',', spec, "points:x,a;x,a;...");
        if (x < 0.0 || x > 1.0 || alpha < 0.0 || alpha > 1.0)
            failSpec(spec,
                     "point " + formatNumber(x) + "," + formatNumber(alpha) + " is outside [0,1]");
        points.push_back({x, alpha});
    }
    sortByX(points);
    return points;
}

std::vector<ColorPoint> greyToWhite() {
    return {{0.0, glm::dvec3(0.3)}, {1.0, glm::dvec3(1.0)}};
}

std::optional<TransferFunction> builtIn(std::string_view name) {
    TransferFunction tf;
    if (name == "default") {
        tf.colors = {{0.0, {0.30, 0.02, 0.01}},
                     {0.40, {0.80, 0.25, 0.05}},
                     {0.70, {1.00, 0.60, 0.20}},
                     {1.0, {1.00, 0.95, 0.85}}};
        tf.opacities = {{0.0, 0.0}, {0.15, 0.0}, {1.0, 0.6}};
    } else if (name == "bone") {
        tf.colors = {
            {0.0, {0.55, 0.45, 0.35}}, {0.5, {0.85, 0.75, 0.60}}, {1.0, {1.0, 0.98, 0.92}}};
        tf.opacities = {{0.0, 0.0}, {0.5, 0.0}, {0.8, 0.9}, {1.0, 0.9}};
    } else if (name == "vessels") {
        tf.colors = {{0.0, {0.40, 0.00, 0.00}},
                     {0.30, {0.70, 0.05, 0.05}},
                     {0.60, {0.95, 0.30, 0.25}},
                     {1.0, {1.00, 0.80, 0.75}}};
        tf.opacities = {{0.0, 0.0}, {0.3, 0.0}, {0.6, 0.8}, {1.0, 0.8}};
    } else {
        return std::nullopt;
    }
    return tf;
}

TransferFunction parseInline(std::string_view body, std::string_view spec) {
    if (std::optional<TransferFunction> named = builtIn(body)) return *named;
    const size_t colon = body.find(':');
    const std::string_view form = body.substr(0, colon);
    const std::string_view args = colon == std::string_view::npos ? "" : body.substr(colon + 1);
    TransferFunction tf;
    tf.colors = greyToWhite();
    if (form == "ramp")
        tf.opacities = parseRamp(args, spec);
    else if (form == "band")
        tf.opacities = parseBand(args, spec);
    else if (form == "points")
        tf.opacities = parsePoints(args, spec);
    else
        failSpec(spec, "unknown form (" + std::string(kAcceptedForms) + ")");
    return tf;
}

// ---- ParaView presets ---------------------------------------------------------------------

const json& selectPreset(const json& doc, const std::string& path) {
    if (doc.is_object()) return doc;
    if (!doc.is_array()) throw IoError(path, "expected a preset object or an array of them");
    for (const json& item : doc)
        if (item.is_object() && item.contains("RGBPoints")) return item;
    throw IoError(path, "no preset object with \"RGBPoints\" in the array");
}

/// Reads a flat array of 4-number groups, e.g. [x, r, g, b, ...].
std::vector<double> readQuads(const json& preset, const std::string& key, const std::string& path) {
    const json& values = preset.at(key);
    if (!values.is_array() || values.empty() || values.size() % 4 != 0)
        throw IoError(
            path, "\"" + key + "\" must be a non-empty array whose length is a " + "multiple of 4");
    std::vector<double> numbers;
    for (const json& v : values) {
        if (!v.is_number() || !std::isfinite(v.get<double>()))
            throw IoError(path, "\"" + key + "\" holds a non-number: " + v.dump());
        numbers.push_back(v.get<double>());
    }
    return numbers;
}

bool inUnit(double v) {
    return v >= 0.0 && v <= 1.0;
}

std::vector<ColorPoint> readColorPoints(const json& preset, const std::string& path) {
    const std::vector<double> q = readQuads(preset, "RGBPoints", path);
    std::vector<ColorPoint> points;
    for (size_t i = 0; i < q.size(); i += 4) {
        if (!inUnit(q[i + 1]) || !inUnit(q[i + 2]) || !inUnit(q[i + 3]))
            throw IoError(path, "\"RGBPoints\" colour at x=" + formatNumber(q[i]) +
                                    " has a component outside [0,1]");
        points.push_back({q[i], {q[i + 1], q[i + 2], q[i + 3]}});
    }
    sortByX(points);
    return points;
}

/// Midpoint and sharpness (the 3rd and 4th numbers) are ignored: segments are linear.
std::vector<OpacityPoint> readOpacityPoints(const json& preset, const std::string& path) {
    const std::vector<double> q = readQuads(preset, "Points", path);
    std::vector<OpacityPoint> points;
    for (size_t i = 0; i < q.size(); i += 4) {
        if (!inUnit(q[i + 1]))
            throw IoError(path, "\"Points\" alpha " + formatNumber(q[i + 1]) +
                                    " at x=" + formatNumber(q[i]) + " is outside [0,1]");
        points.push_back({q[i], q[i + 1]});
    }
    sortByX(points);
    return points;
}

/// Maps positions onto [0,1] by the preset's own range: ParaView rescales a preset to the data
/// range when it applies it, so the file's absolute positions carry no meaning of their own.
void normaliseDomain(TransferFunction& tf, const std::string& path) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const ColorPoint& c : tf.colors) lo = std::min(lo, c.x), hi = std::max(hi, c.x);
    for (const OpacityPoint& o : tf.opacities) lo = std::min(lo, o.x), hi = std::max(hi, o.x);
    if (!std::isfinite(hi - lo)) throw IoError(path, "preset positions span too wide a range");
    auto unit = [lo, hi](double x) { return hi > lo ? (x - lo) / (hi - lo) : 0.0; };
    for (ColorPoint& c : tf.colors) c.x = unit(c.x);
    for (OpacityPoint& o : tf.opacities) o.x = unit(o.x);
}

/// The reader normalises by the span of all points, so the writer makes that span exactly
/// [0,1] with points that repeat the end values (which leaves the function unchanged).
std::vector<OpacityPoint> paddedOpacities(const TransferFunction& tf) {
    double lo = tf.opacities.front().x, hi = tf.opacities.back().x;
    lo = std::min(lo, tf.colors.front().x);
    hi = std::max(hi, tf.colors.back().x);
    std::vector<OpacityPoint> points = tf.opacities;
    if (lo > 0.0) points.insert(points.begin(), {0.0, points.front().alpha});
    if (hi < 1.0) points.push_back({1.0, points.back().alpha});
    return points;
}

}  // namespace

glm::dvec4 TransferFunction::evaluate(double x) const {
    BR_CHECK(!colors.empty() && !opacities.empty());
    x = std::isnan(x) ? 0.0 : std::clamp(x, 0.0, 1.0);  // a NaN must not poison a table entry
    return {interpolate(colors, x, &ColorPoint::rgb),
            interpolate(opacities, x, &OpacityPoint::alpha)};
}

std::vector<glm::vec4> TransferFunction::sampleTable() const {
    std::vector<glm::vec4> table(kTableSize);
    for (int i = 0; i < kTableSize; ++i)
        table[i] = glm::vec4(evaluate(static_cast<double>(i) / (kTableSize - 1)));
    return table;
}

TransferFunction TransferFunction::parse(std::string_view spec) {
    if (spec.ends_with(".json")) return readParaViewPreset(std::string(spec));
    const size_t at = spec.rfind('@');
    TransferFunction tf = parseInline(spec.substr(0, at), spec);
    if (at != std::string_view::npos) {
        std::tie(tf.rangeLo, tf.rangeHi) = parsePair(spec.substr(at + 1), ',', spec, "@LO,HI");
        if (!tf.hasRange()) failSpec(spec, "the range @LO,HI needs LO < HI");
    }
    return tf;
}

TransferFunction TransferFunction::readParaViewPreset(const std::string& path) {
    const json doc = readJsonFile(path, "ParaView preset");
    const json& preset = selectPreset(doc, path);
    if (!preset.contains("RGBPoints")) throw IoError(path, "missing \"RGBPoints\"");
    TransferFunction tf;
    tf.colors = readColorPoints(preset, path);
    const bool hasPoints = preset.contains("Points");
    if (hasPoints) tf.opacities = readOpacityPoints(preset, path);
    normaliseDomain(tf, path);
    if (!hasPoints) tf.opacities = {{0.0, 0.0}, {1.0, 1.0}};
    return tf;
}

void TransferFunction::writeParaViewPreset(const std::string& path, const std::string& name) const {
    BR_CHECK(!colors.empty() && !opacities.empty());
    json rgbPoints = json::array(), points = json::array();
    for (const ColorPoint& c : colors)
        for (double v : {c.x, c.rgb.r, c.rgb.g, c.rgb.b}) rgbPoints.push_back(v);
    for (const OpacityPoint& o : paddedOpacities(*this))
        for (double v : {o.x, o.alpha, 0.5, 0.0}) points.push_back(v);
    json preset = json::object();
    preset["Name"] = name;
    preset["ColorSpace"] = "RGB";
    preset["RGBPoints"] = std::move(rgbPoints);
    preset["Points"] = std::move(points);
    writeFileAtomically(path, json::array({std::move(preset)}).dump(2) + "\n");
}

}  // namespace brickray
