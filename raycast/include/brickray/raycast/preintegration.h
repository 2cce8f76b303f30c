/// @file preintegration.h
/// Pre-integrated classification (Engel, Kraus and Ertl 2001): a ray segment between two lattice
/// samples is classified by the integral of the transfer function over the values it runs
/// through, linearly from the front sample's to the back sample's, instead of by its back sample
/// alone, so that a narrow band between two samples is not missed. The model (extinction linear
/// between table entries, the extinction-weighted mean colour of Lum, Wilson and Ma 2004) is in
/// shaders/br_shared.h. This is its double-precision oracle: the CPU reference classifies with
/// segment(), and the GPU's table (GpuPreintegration) is checked against entry().
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace brickray {

/// Extinction per step of a table entry of opacity `alphaPerVoxel`: stepVoxels * -ln(1 - a),
/// capped at BR_PREINT_MAX_EXTINCTION per voxel (a = 1).
double preintExtinction(double alphaPerVoxel, double stepVoxels);

/// The pre-integrated transfer function of one 1D table at one step, in double.
class PreintegratedTransfer {
  public:
    /// `table`: TransferFunction::sampleTable() (straight colour, opacity per voxel).
    PreintegratedTransfer(const std::vector<glm::vec4>& table, double stepVoxels);

    int size() const { return int(sigma_.size()); }

    /// Straight colour and opacity of a segment whose value runs from table coordinate `front`
    /// to `back` (each in [0, 1]) over one step, integrated in closed form.
    glm::dvec4 segment(double front, double back) const;

    /// Entry (front i, back j) of the table GpuPreintegration builds: colour associated.
    glm::dvec4 entry(int front, int back) const;

  private:
    /// Extinction and extinction-weighted colour integrated over entries [x0, x1] (entry units).
    glm::dvec4 integral(double x0, double x1) const;
    /// The mean of the integral over [x0, x1] (x0 == x1: the value there) as colour and opacity.
    static glm::dvec4 fromMean(glm::dvec4 mean);

    std::vector<glm::dvec4> sigma_;   ///< per entry: (sigma, sigma * colour)
    std::vector<glm::dvec4> prefix_;  ///< integral of sigma_ from entry 0 to entry k
};

}  // namespace brickray
