#include <brickray/core/camera.h>

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include <brickray/core/error.h>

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

}  // namespace brickray
