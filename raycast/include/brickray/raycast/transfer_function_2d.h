/// @file transfer_function_2d.h
/// 2D transfer functions over (value, gradient magnitude): rectangle widgets, sampled into a
/// table of kValues x kGradients RGBA entries that the GPU ray caster (BR_TF2D=1) and the CPU
/// reference renderer look up with the same bilinear interpolation.
///
/// Gradient magnitude is the length of the tetrahedron gradient (offsets h = 0.5 voxel) in box
/// units: data units per voxel, not per world unit, so a transfer function does not depend on
/// the voxel spacing. Opacity is per voxel of step, as in the 1D table; renderers correct it
/// for the step with 1 - (1 - a)^step.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/core/volume.h>

namespace brickray {

/// One rectangle of the (value, gradient magnitude) plane with a constant colour and opacity.
struct Tf2dWidget {
    glm::dvec2 value{0.0, 1.0};  ///< [lo, hi] in transfer-function coordinates [0,1]
    glm::dvec2 gradient{
        0.0, std::numeric_limits<double>::infinity()};  ///< [lo, hi], data units per voxel
    glm::dvec3 color{1.0};
    double opacity = 1.0;  ///< per voxel of step
};

/// A 2D transfer function: a list of widgets, a value range and a gradient-magnitude range.
class TransferFunction2D {
  public:
    static constexpr int kValues = 256;     ///< table columns (value), BR_TF2D_VALUES
    static constexpr int kGradients = 128;  ///< table rows (gradient magnitude), BR_TF2D_GRADIENTS

    std::vector<Tf2dWidget> widgets;
    /// Data values that value coordinates 0 and 1 map to; unset (lo == hi): the volume's range.
    double rangeLo = 0.0, rangeHi = 0.0;
    /// Gradient magnitude (data units per voxel) of the last table row; 0: unset, then the
    /// value range's spread (hi - lo), the gradient of a full-range step across one voxel.
    /// Larger magnitudes clamp to the last row.
    double gradientMax = 0.0;

    bool hasRange() const { return rangeHi > rangeLo; }

    /// Samples the table: entry (i, j) at value coordinate i / (kValues - 1) and gradient
    /// magnitude j / (kGradients - 1) * gradientMax, at index j * kValues + i. Overlapping
    /// widgets combine to the largest opacity and the opacity-weighted mean colour.
    std::vector<glm::vec4> sampleTable(double gradientMaxUsed) const;

    /// Reads `{"widgets":[{"value":[lo,hi],"gradient":[lo,hi],"color":[r,g,b],"opacity":a}],
    /// "range":[lo,hi], "gradientMax":G}` ("gradient", default every magnitude, "range" and
    /// "gradientMax" optional). Throws IoError
    /// when the file cannot be read or is not JSON, InputError naming the file for bad content.
    static TransferFunction2D readJson(const std::string& path);
};

/// The data range that value coordinates 0 and 1 map to (as transferRange() for 1D).
glm::dvec2 transferRange2D(const TransferFunction2D& tf, const VolumeDesc& volume);
/// The gradient magnitude of the last table row: tf.gradientMax, or the range's spread.
double gradientMax2D(const TransferFunction2D& tf, const VolumeDesc& volume);

/// Bilinear lookup in a sampled table at value coordinate c and gradient coordinate g (both
/// clamped to [0,1]), in double precision: the shader's br_classify2D step by step.
glm::dvec4 lookupTable2D(const std::vector<glm::dvec4>& table, double c, double g);

/// The summed-area table of (alpha > 0): entry (j + 1) * (kValues + 1) + (i + 1) counts the
/// non-transparent entries in rows 0..j and columns 0..i; row and column 0 are zero.
std::vector<uint32_t> alphaSummedArea(const std::vector<glm::vec4>& table);

}  // namespace brickray
