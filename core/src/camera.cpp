#include <brickray/core/camera.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <brickray/core/error.h>
#include <brickray/core/json_file.h>

namespace brickray {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> parseNumbers(std::string_view text, std::string_view what) {
    std::vector<double> out;
    size_t pos = 0;
    while (pos <= text.size()) {
        size_t comma = text.find(',', pos);
        if (comma == std::string_view::npos) comma = text.size();
        std::string item(text.substr(pos, comma - pos));
        char* end = nullptr;
        double v = std::strtod(item.c_str(), &end);
        if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v))
            throw InputError("bad number '" + item + "' in " + std::string(what));
        out.push_back(v);
        pos = comma + 1;
    }
    return out;
}

glm::dvec3 parseVec3(std::string_view text, std::string_view key) {
    auto v = parseNumbers(text, key);
    if (v.size() != 3) throw InputError("camera " + std::string(key) + " needs 3 numbers");
    return {v[0], v[1], v[2]};
}

}  // namespace

CameraBasis cameraBasis(const Camera& c) {
    glm::dvec3 f = c.center - c.eye;
    if (glm::length(f) == 0.0) throw InputError("camera eye and center are the same point");
    f = glm::normalize(f);
    glm::dvec3 r = glm::cross(f, c.up);
    if (glm::length(r) < 1e-12) throw InputError("camera up vector is parallel to the view");
    r = glm::normalize(r);
    if (!(c.fovDegrees > 0.0 && c.fovDegrees < 180.0))
        throw InputError("camera fov must be in (0, 180) degrees");
    return {f, r, glm::cross(r, f), std::tan(0.5 * c.fovDegrees * kPi / 180.0)};
}

glm::dvec3 Camera::rayDirection(int x, int y, int width, int height) const {
    CameraBasis b = cameraBasis(*this);
    double aspect = double(width) / double(height);
    double ndcX = (2.0 * (x + 0.5) / width - 1.0) * b.tanHalfFov * aspect;
    double ndcY = (1.0 - 2.0 * (y + 0.5) / height) * b.tanHalfFov;
    return glm::normalize(b.forward + ndcX * b.right + ndcY * b.up);
}

CameraBasis boxCameraBasis(const Camera& camera, const VolumeDesc& volume) {
    CameraBasis b = cameraBasis(camera);
    b.forward = volume.toBoxAxes(b.forward);
    b.right = volume.toBoxAxes(b.right);
    b.up = volume.toBoxAxes(b.up);
    return b;
}

Camera Camera::orbit(const VolumeDesc& volume, double azimuthDeg, double elevationDeg,
                     double distance, double fovDegrees) {
    if (!(distance > 0.0) || !std::isfinite(distance))
        throw InputError("orbit distance must be a positive number");
    glm::dvec3 ext = volume.extent();
    double largest = std::max(ext.x, std::max(ext.y, ext.z));
    double az = azimuthDeg * kPi / 180.0, el = elevationDeg * kPi / 180.0;
    glm::dvec3 dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    Camera c;
    c.center = volume.center();
    c.eye = c.center + dir * (distance * largest);
    c.up = std::abs(std::sin(el)) > 0.999 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    c.fovDegrees = fovDegrees;
    return c;
}

Camera Camera::parseOrbit(std::string_view spec, const VolumeDesc& volume) {
    auto v = parseNumbers(spec, "--orbit (expected AZ,EL,DIST)");
    if (v.size() != 3) throw InputError("--orbit expects AZ,EL,DIST (3 numbers)");
    return orbit(volume, v[0], v[1], v[2]);
}

Camera Camera::parse(std::string_view spec, const VolumeDesc& volume) {
    Camera c = orbit(volume, 30.0, 20.0, 2.2);
    // Split on the '=' signs: each key runs up to the comma before the next key.
    std::string s(spec);
    size_t pos = 0;
    while (pos < s.size()) {
        size_t eq = s.find('=', pos);
        if (eq == std::string::npos)
            throw InputError("camera spec '" + s + "': expected key=value");
        std::string key = s.substr(pos, eq - pos);
        size_t next = s.find('=', eq + 1);
        size_t end = s.size();
        if (next != std::string::npos) {
            end = s.rfind(',', next);
            if (end == std::string::npos || end <= eq)
                throw InputError("camera spec '" + s + "' is malformed");
        }
        std::string value = s.substr(eq + 1, end - eq - 1);
        if (key == "eye")
            c.eye = parseVec3(value, key);
        else if (key == "center")
            c.center = parseVec3(value, key);
        else if (key == "up")
            c.up = parseVec3(value, key);
        else if (key == "fov") {
            auto fov = parseNumbers(value, key);
            if (fov.size() != 1) throw InputError("camera fov needs one number");
            c.fovDegrees = fov[0];
        } else
            throw InputError("unknown camera key '" + key + "' (expected eye, center, up, fov)");
        pos = end + 1;
    }
    cameraBasis(c);  // validate
    return c;
}

// ---- CameraPath -------------------------------------------------------------------------

namespace {

using nlohmann::json;

std::string formatTime(double t) {
    std::ostringstream out;
    out << t;
    return out.str();
}

[[noreturn]] void pathError(const std::string& source, const std::string& what) {
    throw InputError(source + ": " + what);
}

glm::dvec3 jsonVec3(const json& j, const std::string& source, const std::string& what) {
    if (!j.is_array() || j.size() != 3)
        pathError(source, what + ": expected an array of 3 numbers");
    glm::dvec3 v;
    for (int i = 0; i < 3; ++i) {
        if (!j[i].is_number() || !std::isfinite(j[i].get<double>()))
            pathError(source, what + ": expected finite numbers");
        v[i] = j[i].get<double>();
    }
    return v;
}

double jsonNumber(const json& j, const std::string& source, const std::string& what) {
    if (!j.is_number() || !std::isfinite(j.get<double>()))
        pathError(source, what + ": expected a finite number");
    return j.get<double>();
}

CameraPath::Keyframe readKeyframe(const json& k, const std::string& source, size_t index) {
    std::string what = "keyframe " + std::to_string(index);
    if (!k.is_object()) pathError(source, what + ": expected an object");
    for (const char* key : {"time", "eye", "center", "up"})
        if (!k.contains(key)) pathError(source, what + ": missing \"" + key + "\"");
    CameraPath::Keyframe out;
    out.time = jsonNumber(k["time"], source, what + " \"time\"");
    out.camera.eye = jsonVec3(k["eye"], source, what + " \"eye\"");
    out.camera.center = jsonVec3(k["center"], source, what + " \"center\"");
    out.camera.up = jsonVec3(k["up"], source, what + " \"up\"");
    if (k.contains("fov")) out.camera.fovDegrees = jsonNumber(k["fov"], source, what + " \"fov\"");
    return out;
}

/// Linear interpolation of two keyframes' cameras at fraction s in [0, 1]; up normalised.
Camera lerpCamera(const Camera& a, const Camera& b, double s) {
    Camera c;
    c.eye = glm::mix(a.eye, b.eye, s);
    c.center = glm::mix(a.center, b.center, s);
    glm::dvec3 up = glm::mix(glm::normalize(a.up), glm::normalize(b.up), s);
    c.up = glm::length(up) > 0.0 ? glm::normalize(up) : up;
    c.fovDegrees = glm::mix(a.fovDegrees, b.fovDegrees, s);
    return c;
}

}  // namespace

CameraPath::CameraPath(std::vector<Keyframe> keyframes, const std::string& source)
    : keyframes_(std::move(keyframes)) {
    if (keyframes_.empty()) pathError(source, "needs at least 1 keyframe");
    for (size_t i = 0; i < keyframes_.size(); ++i) {
        const Keyframe& k = keyframes_[i];
        std::string what = "keyframe " + std::to_string(i);
        if (i > 0 && !(k.time > keyframes_[i - 1].time))
            pathError(source, what + ": time " + formatTime(k.time) +
                                  " is not after the previous keyframe's " +
                                  formatTime(keyframes_[i - 1].time) + " (times must increase)");
        if (glm::length(k.camera.up) == 0.0) pathError(source, what + ": degenerate \"up\" (zero)");
        try {
            cameraBasis(k.camera);
        } catch (const InputError& e) {
            pathError(source, what + ": " + e.what());
        }
        // Opposite up vectors of neighbours would pass through zero half-way.
        if (i > 0 && glm::dot(glm::normalize(k.camera.up),
                              glm::normalize(keyframes_[i - 1].camera.up)) < -0.999)
            pathError(source, what + ": degenerate \"up\" (opposite to the previous keyframe's)");
    }
}

CameraPath CameraPath::readJson(const std::string& path) {
    const json doc = readJsonFile(path, "camera path");
    if (!doc.is_object() || !doc.contains("keyframes") || !doc["keyframes"].is_array())
        pathError(path, "missing \"keyframes\" array");
    std::vector<Keyframe> keyframes;
    for (const json& k : doc["keyframes"])
        keyframes.push_back(readKeyframe(k, path, keyframes.size()));
    return CameraPath(std::move(keyframes), path);
}

Camera CameraPath::at(double time) const {
    if (!(time > keyframes_.front().time)) return keyframes_.front().camera;
    if (!(time < keyframes_.back().time)) return keyframes_.back().camera;
    // The first keyframe after `time`; its predecessor is at or before it.
    auto next = std::upper_bound(keyframes_.begin(), keyframes_.end(), time,
                                 [](double t, const Keyframe& k) { return t < k.time; });
    const Keyframe& a = *(next - 1);
    if (time == a.time) return a.camera;
    return lerpCamera(a.camera, next->camera, (time - a.time) / (next->time - a.time));
}

std::vector<Camera> CameraPath::sample(int frames) const {
    if (frames < 1)
        throw InputError("camera path: frames must be at least 1, not " + std::to_string(frames));
    double t0 = keyframes_.front().time, t1 = keyframes_.back().time;
    std::vector<Camera> cameras;
    for (int i = 0; i < frames; ++i)
        cameras.push_back(at(frames == 1 ? t0 : t0 + (t1 - t0) * double(i) / double(frames - 1)));
    return cameras;
}

}  // namespace brickray
