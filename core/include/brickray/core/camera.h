/// @file camera.h
/// A pinhole camera. Rays start at the eye; pixel (x, y) (row 0 at the top) looks through its
/// centre. Ray parameter t is world distance from the eye, which anchors the sample lattice
/// t_i = i * dt: a ray's samples depend on the camera alone, never on what the ray crosses.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/core/volume.h>

namespace brickray {

/// Eye, target, up vector and vertical field of view, in world coordinates.
struct Camera {
    glm::dvec3 eye{0.0, 0.0, 5.0};
    glm::dvec3 center{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fovDegrees = 30.0;  ///< vertical field of view

    /// Unit direction of the ray through the centre of pixel (x, y) of a width x height image.
    glm::dvec3 rayDirection(int x, int y, int width, int height) const;

    /// Camera orbiting the volume's centre: azimuth about +z from +x, elevation above the xy
    /// plane (degrees), distance from the centre in units of the volume's largest world extent
    /// (0.4 puts the eye inside). Up is +z (or +y when looking straight along z).
    static Camera orbit(const VolumeDesc& volume, double azimuthDeg, double elevationDeg,
                        double distance, double fovDegrees = 30.0);

    /// Parses "eye=X,Y,Z,center=X,Y,Z,up=X,Y,Z,fov=DEG" (keys in any order; omitted keys keep
    /// the defaults of orbit(volume, 30, 20, 2.2)). Throws InputError.
    static Camera parse(std::string_view spec, const VolumeDesc& volume);
    /// Parses "AZ,EL,DIST" for orbit(). Throws InputError.
    static Camera parseOrbit(std::string_view spec, const VolumeDesc& volume);
};

/// The camera basis the ray generation uses; shared by the GPU parameters and the CPU renderer.
struct CameraBasis {
    glm::dvec3 forward, right, up;  ///< orthonormal
    double tanHalfFov;
};
/// Throws InputError when eye == center or up is parallel to the view direction.
CameraBasis cameraBasis(const Camera& camera);
/// The camera's basis along a volume's box axes (its direction's inverse applied), the frame
/// the renderers cast rays in: a turned volume is drawn as the axis-aligned one seen through
/// the inversely turned camera. A reflection turns the basis left-handed, as it must; the same
/// basis as cameraBasis() for an axis-aligned volume.
CameraBasis boxCameraBasis(const Camera& camera, const VolumeDesc& volume);

/// A camera animation: keyframes at increasing times, read from JSON
///   {"keyframes": [{"time": 0, "eye": [x,y,z], "center": [x,y,z], "up": [x,y,z], "fov": 30}, ...]}
/// ("fov" optional, 30 degrees). Between keyframes eye, center, up and fov are interpolated
/// linearly (up then normalised): the path passes through every keyframe exactly and never
/// overshoots, so an eye placed outside the volume at both ends of a segment cannot swing into
/// it as a spline's would. A smooth curve takes more keyframes.
class CameraPath {
  public:
    struct Keyframe {
        double time = 0.0;
        Camera camera;
    };

    /// Throws InputError (prefixed with `source`, e.g. the file name) when there is no keyframe,
    /// times do not increase, or a keyframe's (or an interpolated) up vector is degenerate.
    explicit CameraPath(std::vector<Keyframe> keyframes, const std::string& source = "camera path");
    /// Reads the JSON above. Throws IoError (cannot open, invalid JSON) or InputError naming
    /// the file and the problem.
    static CameraPath readJson(const std::string& path);

    const std::vector<Keyframe>& keyframes() const { return keyframes_; }
    /// The camera at `time`; times outside the keyframes' span clamp to the first or last.
    Camera at(double time) const;
    /// `frames` cameras (frames >= 1) at times evenly spaced from the first keyframe's to the
    /// last's, both included (one frame: the first keyframe). Throws InputError for frames < 1.
    std::vector<Camera> sample(int frames) const;

  private:
    std::vector<Keyframe> keyframes_;
};

}  // namespace brickray
