/// @file transfer_function.h
/// 1D transfer functions: colour and opacity control points over a normalised domain [0,1],
/// mapped onto a value range of the data, and sampled into a table that the GPU ray caster
/// and the CPU reference renderer both read the same way.
///
/// Opacity is "per voxel of step": the opacity a sample contributes when the step is 1 voxel;
/// renderers correct it for other steps with 1 - (1 - a)^step.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace brickray {

/// A colour or opacity control point; x in [0,1] of the transfer-function domain.
struct ColorPoint {
    double x;
    glm::dvec3 rgb;
};
struct OpacityPoint {
    double x;
    double alpha;
};

/// A piecewise-linear 1D transfer function.
class TransferFunction {
  public:
    /// Number of entries of the sampled table (sampleTable()).
    static constexpr int kTableSize = 1024;

    std::vector<ColorPoint> colors;       ///< sorted by x; at least one
    std::vector<OpacityPoint> opacities;  ///< sorted by x; at least one
    /// Data values that x = 0 and x = 1 map to. When unset (lo == hi), the renderer uses the
    /// volume's value range, as ParaView does when it applies a preset.
    double rangeLo = 0.0, rangeHi = 0.0;

    bool hasRange() const { return rangeHi > rangeLo; }

    /// Evaluates the control points at x (clamped to [0,1]): linear interpolation.
    glm::dvec4 evaluate(double x) const;

    /// Samples kTableSize entries at x = i / (kTableSize - 1); RGBA, alpha per unit step.
    std::vector<glm::vec4> sampleTable() const;

    /// Parses a specification:
    ///  - a path to a ParaView JSON colour-map preset (a file ending in .json): an object or an
    ///    array of objects; "RGBPoints" [x,r,g,b,...] and optional "Points" [x,a,mid,sharp,...]
    ///    (midpoint and sharpness are read but ignored: linear segments), positions normalised
    ///    by the preset's own range;
    ///  - "ramp:LO:HI"   opacity 0 at LO rising linearly to 1 at HI (grey-to-white colour);
    ///  - "band:LO:HI"   opacity 1 on [LO,HI], 0 outside, with 1/64-wide linear edges;
    ///  - "points:x,a;x,a;..."  opacity points (grey-to-white colour);
    ///  - a built-in name: "default", "bone", "vessels".
    /// Any of the inline forms may end in "@LO,HI" to set the data range explicitly.
    /// Throws InputError (or IoError for a preset file) naming the problem.
    static TransferFunction parse(std::string_view spec);

    /// Reads a ParaView JSON preset file (see parse()).
    static TransferFunction readParaViewPreset(const std::string& path);
    /// Writes the function as a ParaView JSON preset that readParaViewPreset() reads back.
    void writeParaViewPreset(const std::string& path, const std::string& name) const;
};

}  // namespace brickray
