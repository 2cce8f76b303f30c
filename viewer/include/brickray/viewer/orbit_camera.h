/// @file orbit_camera.h
/// The viewer's camera: an orbit around a target that starts at the volume's centre, with pan
/// (moving the target in the image plane) and zoom (the distance). Pure arithmetic, no window.
#pragma once

#include <glm/glm.hpp>

#include <brickray/core/camera.h>
#include <brickray/core/volume.h>

namespace brickray::viewer {

struct OrbitCamera {
    double azimuthDeg = 30.0, elevationDeg = 20.0;  ///< as Camera::orbit
    double distance = 2.5;     ///< eye to target, in units of the volume's largest extent
    glm::dvec3 panWorld{0.0};  ///< target offset from the volume's centre, world units
    double fovDegrees = 30.0;

    /// Turns by degrees; elevation stays within (-89, 89) so that up is never the view direction.
    void orbit(double dAzimuthDeg, double dElevationDeg);
    /// Moves the target by (dx, dy) fractions of the image height at the target (x right, y up).
    void pan(const VolumeDesc& volume, double dx, double dy);
    /// Divides the distance by `factor` (> 1 comes closer).
    void zoom(double factor);
    /// The default view (that of `brickray render`).
    void reset();
    /// Centres the target and sets the distance at which the volume's bounding sphere fills the
    /// view; keeps the direction.
    void fit(const VolumeDesc& volume);
    Camera camera(const VolumeDesc& volume) const;
};

}  // namespace brickray::viewer
