/// @file reference_renderer.h
/// The oracle: a dense CPU ray caster with no skipping, in double precision, on the same
/// camera model, sample lattice and transfer-function table as the GPU path. It reads the
/// source volume directly. Tests measure GPU images against it.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <brickray/core/image.h>
#include <brickray/core/volume.h>
#include <brickray/raycast/render_settings.h>

namespace brickray {

class BrkFile;
struct BrickLayout;

/// Voxels the oracle reads, in data units, with coordinates clamped to the volume
/// (clamp-to-edge).
class VoxelSource {
  public:
    virtual ~VoxelSource() = default;
    virtual const VolumeDesc& desc() const = 0;
    virtual float clampedAt(glm::ivec3 p) const = 0;
    /// The 2x2x2 voxels from `base` (each clamped), x fastest: what one trilinear sample reads.
    virtual void corners(glm::ivec3 base, float out[8]) const;
};

/// A dense volume as a VoxelSource.
class DenseVoxels : public VoxelSource {
  public:
    explicit DenseVoxels(const DenseVolume& volume) : volume_(volume) {}
    const VolumeDesc& desc() const override { return volume_.desc(); }
    float clampedAt(glm::ivec3 p) const override { return volume_.clampedAt(p); }
    void corners(glm::ivec3 base, float out[8]) const override;

  private:
    const DenseVolume& volume_;
};

/// One level of a .brk file as a VoxelSource: a brick is read (checksum checked) the first time
/// a sample reaches it and kept, as stored, until the source is destroyed. Memory grows with the
/// Data bricks the rays touch, never with the volume: an 8 GiB file can be the oracle of a view.
/// Thread-safe. Read errors are thrown as IoError from the sample that needed the brick.
class BrkLevelVoxels : public VoxelSource {
  public:
    BrkLevelVoxels(const BrkFile& file, int level);
    ~BrkLevelVoxels() override;
    const VolumeDesc& desc() const override { return desc_; }
    float clampedAt(glm::ivec3 p) const override;
    void corners(glm::ivec3 base, float out[8]) const override;
    /// Data bricks read so far and their stored (decoded) bytes.
    uint64_t bricksRead() const { return bricksRead_.load(); }
    uint64_t bytesHeld() const { return bytesHeld_.load(); }

  private:
    const uint8_t* payload(size_t brick) const;

    const BrkFile& file_;
    int level_;
    VolumeDesc desc_;
    const BrickLayout& layout_;
    std::vector<uint8_t> kinds_;    ///< BrickKind per brick
    std::vector<float> constants_;  ///< value of a non-Data brick
    mutable std::unique_ptr<std::atomic<const std::vector<uint8_t>*>[]> loaded_;
    mutable std::mutex loading_;
    mutable std::atomic<uint64_t> bricksRead_{0}, bytesHeld_{0};
};

/// How the oracle runs. (Empty bricks need no option: they hold their value, the background,
/// which the oracle reads like any voxel.)
struct ReferenceOptions {
    int threads = 0;  ///< 0: hardware concurrency
    /// With RenderSettings::adaptiveStep: the regions (the skip maps' grid, at the settings'
    /// region size) whose ranges give each region its step shift, as on the GPU
    /// (adaptive_step.h). Required then.
    const RegionGrid* adaptiveRegions = nullptr;
};

/// Renders `volume` on the CPU, in any mode (skipping settings are ignored: the oracle samples
/// every lattice point). `depth` (optional) receives the world distance of the first hit.
Image renderReference(const VoxelSource& volume, const Camera& camera,
                      const RenderSettings& settings, const ReferenceOptions& options = {},
                      RenderStats* stats = nullptr, std::vector<float>* depth = nullptr);
/// renderReference() of a dense volume.
Image renderReference(const DenseVolume& volume, const Camera& camera,
                      const RenderSettings& settings, const ReferenceOptions& options = {},
                      RenderStats* stats = nullptr, std::vector<float>* depth = nullptr);

/// The sample at box point u (clamp-to-edge), data units, as the reference takes it.
double referenceSample(const DenseVolume& volume, glm::dvec3 u, Interpolation interpolation);

/// The tetrahedron gradient (offsets h = 0.5 voxel, positions clamped to the box) at box point
/// u, in data units per voxel (box units), as br_gradient() computes it in the shader.
glm::dvec3 referenceGradient(const DenseVolume& volume, glm::dvec3 u, Interpolation interpolation);

}  // namespace brickray
