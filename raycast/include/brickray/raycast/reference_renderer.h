/// @file reference_renderer.h
/// The oracle: a dense CPU ray caster with no skipping, in double precision, on the same
/// camera model, sample lattice and transfer-function table as the GPU path. It reads the
/// source volume directly. Tests measure GPU images against it.
#pragma once

#include <cstdint>
#include <vector>

#include <brickray/core/image.h>
#include <brickray/core/volume.h>
#include <brickray/raycast/render_settings.h>

namespace brickray {

/// Optional knowledge the oracle needs to model page-table kinds that are not in the voxels.
struct ReferenceOptions {
    /// When not empty: one flag per brick of size `brickSize` (x fastest); samples whose brick
    /// is flagged contribute nothing, as an Empty page-table entry makes them.
    std::vector<uint8_t> emptyBricks;
    int brickSize = 0;
    int threads = 0;  ///< 0: hardware concurrency
};

/// Renders `volume` on the CPU, in any mode (skipping settings are ignored: the oracle samples
/// every lattice point). `depth` (optional) receives the world distance of the first hit.
Image renderReference(const DenseVolume& volume, const Camera& camera,
                      const RenderSettings& settings, const ReferenceOptions& options = {},
                      RenderStats* stats = nullptr, std::vector<float>* depth = nullptr);

/// The sample at box point u (clamp-to-edge), data units, as the reference takes it.
double referenceSample(const DenseVolume& volume, glm::dvec3 u, Interpolation interpolation);

/// The tetrahedron gradient (offsets h = 0.5 voxel, positions clamped to the box) at box point
/// u, in data units per voxel (box units), as br_gradient() computes it in the shader.
glm::dvec3 referenceGradient(const DenseVolume& volume, glm::dvec3 u, Interpolation interpolation);

}  // namespace brickray
