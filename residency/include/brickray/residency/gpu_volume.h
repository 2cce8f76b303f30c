/// @file gpu_volume.h
/// A volume as the ray caster sees it: either bricked (pool + page table + constant values) or,
/// as the seam-free baseline that tests compare against, one dense 3D texture.
#pragma once

#include <memory>

#include <brickray/bricking/bricker.h>
#include <brickray/residency/brick_pool.h>

namespace brickray {

/// Where the bricks of a BrickedVolume went on the GPU.
struct GpuBrickedVolume {
    VolumeDesc desc;
    BrickLayout layout;
    std::unique_ptr<BrickPool> pool;
    std::unique_ptr<PageTable> pageTable;
    gl::Texture constants;  ///< constant-brick values in the atlas format, BR_CONSTANTS_WIDTH wide
    int residentBricks = 0;
    int constantBricks = 0;
    int emptyBricks = 0;
    size_t gpuBytes() const;
};

/// Options of uploadAll().
struct UploadOptions {
    bool linearFilter = true;  ///< hardware trilinear filtering on the atlas
    /// 0 puts brick i in slot i; any other value permutes the slots with that seed, so that
    /// tests can show the image does not depend on where bricks land.
    uint32_t slotShuffleSeed = 0;
};

/// The first-light residency: every Data brick gets a slot, every Constant brick a constant
/// entry, Empty bricks an empty entry. Throws GlError when the pool cannot be allocated.
GpuBrickedVolume uploadAll(const BrickedVolume& volume, const UploadOptions& options = {});

/// A whole volume in one 3D texture (at most the GL 3D-texture limit per axis).
struct GpuDenseVolume {
    VolumeDesc desc;
    gl::Texture texture;
};
GpuDenseVolume uploadDense(const DenseVolume& volume, bool linearFilter = true);

}  // namespace brickray
