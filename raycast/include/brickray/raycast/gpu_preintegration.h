/// @file gpu_preintegration.h
/// The pre-integrated classification table on the GPU (shaders/preintegrate.comp): built from
/// the 1D table by two compute passes whenever the transfer function or the step changes, so a
/// transfer-function edit pays for it (RenderStats::preintMs) and an unchanged frame does not.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include <brickray/core/gl.h>
#include <brickray/core/shader.h>

namespace brickray {

/// The N x N table (N = the 1D table's size), entry (front i, back j) at j * N + i, RGBA with
/// colour associated; needs a current GL context for its whole life.
class GpuPreintegration {
  public:
    explicit GpuPreintegration(const ShaderLibrary& shaders = ShaderLibrary());

    /// Builds the table of `table` (TransferFunction::sampleTable(): straight colour, opacity
    /// per voxel) at `stepVoxels` unless it is the one built last. Returns the build time in ms
    /// (finished on the GPU), 0 when the table is reused.
    double ensure(const std::vector<glm::vec4>& table, double stepVoxels);

    /// The table last built (bind at BR_BIND_PREINT).
    const gl::Buffer& table() const { return table_; }
    /// Reads the table back (tests).
    std::vector<glm::vec4> download() const;

    /// GPU bytes of the table and its build buffers for a 1D table of `tableSize` entries.
    static size_t bytes(int tableSize);

  private:
    gl::ComputeProgram prefixProgram_, tableProgram_;
    gl::Buffer input_, prefix_, table_;
    std::vector<glm::vec4> lastTable_;
    double lastStep_ = 0.0;
    int size_ = 0;
};

}  // namespace brickray
