#include <brickray/viewer/orbit_camera.h>

#include <algorithm>
#include <cmath>

namespace brickray::viewer {
namespace {

double largestExtent(const VolumeDesc& volume) {
    glm::dvec3 e = volume.extent();
    return std::max({e.x, e.y, e.z});
}

}  // namespace

void OrbitCamera::orbit(double dAzimuthDeg, double dElevationDeg) {
    azimuthDeg = std::fmod(azimuthDeg + dAzimuthDeg, 360.0);
    elevationDeg = std::clamp(elevationDeg + dElevationDeg, -89.0, 89.0);
}

void OrbitCamera::pan(const VolumeDesc& volume, double dx, double dy) {
    CameraBasis basis = cameraBasis(camera(volume));
    double viewHeight = 2.0 * basis.tanHalfFov * distance * largestExtent(volume);
    panWorld += (dx * basis.right + dy * basis.up) * viewHeight;
}

void OrbitCamera::zoom(double factor) {
    if (factor > 0.0) distance = std::clamp(distance / factor, 1e-3, 1e3);
}

void OrbitCamera::reset() {
    *this = OrbitCamera();
}

void OrbitCamera::fit(const VolumeDesc& volume) {
    double radius = 0.5 * glm::length(volume.extent());
    double halfFov = glm::radians(0.5 * fovDegrees);
    panWorld = glm::dvec3(0.0);
    distance = radius / std::sin(halfFov) / largestExtent(volume);
}

Camera OrbitCamera::camera(const VolumeDesc& volume) const {
    Camera c = Camera::orbit(volume, azimuthDeg, elevationDeg, distance, fovDegrees);
    c.eye += panWorld;
    c.center += panWorld;
    return c;
}

}  // namespace brickray::viewer
