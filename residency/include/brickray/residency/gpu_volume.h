/// @file gpu_volume.h
/// A volume as the ray caster sees it: either bricked (pool + page table + constant values) or,
/// as the seam-free baseline that tests compare against, one dense 3D texture.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/residency/brick_pool.h>
#include <brickray/residency/page_table.h>

namespace brickray {

/// One level of detail as the stacked page table holds it (level k: voxels 2^k times larger).
struct GpuLevel {
    glm::ivec3 dims{0};    ///< voxels per axis
    glm::ivec3 grid{0};    ///< bricks per axis
    int pageZ = 0;         ///< first z of the level in the stacked page table
    uint32_t firstId = 0;  ///< id of the level's first Data brick (ids run through all levels)
    /// Index in the level of each of its Data bricks, in id order. Only Data bricks have ids:
    /// they alone are ever missing, requested or resident, so that the request stamps and the
    /// residency state follow the stored bricks, not the box.
    std::vector<uint32_t> dataBricks;
};

/// The (level, index in the level) of a Data brick's id.
std::pair<int, size_t> locateBrick(const std::vector<GpuLevel>& levels, uint32_t id);

/// Residency feedback (br_shared.h BR_BIND_FEEDBACK): the request and used lists the shader
/// appends to, and the stamps that keep each list free of duplicates within a frame.
struct GpuFeedback {
    gl::Buffer lists;          ///< uint [2 + requestCapacity + usedCapacity]
    gl::Buffer requestStamps;  ///< uint per brick id (per Data brick)
    gl::Buffer usedStamps;     ///< uint per pool slot
    int requestCapacity = 0, usedCapacity = 0;
    uint32_t frame = 1;  ///< stamp of the frame being rendered (>= 1; stamps start at 0)
    GpuFeedback(int requestCapacity, size_t brickIds, int slots);
    size_t bytes() const { return lists.size() + requestStamps.size() + usedStamps.size(); }
    /// Zeroes the list counters (before a frame).
    void resetCounters();
};

/// Which level of detail each sample wants (volumes with levels only): the coarsest level k
/// with 2^k <= t * footprint * bias, plus the shift. GpuRaycaster::render reads it.
struct LevelOfDetail {
    double bias = 1.0;   ///< a voxel may be this many pixel footprints large (2^lod-bias)
    int levelShift = 0;  ///< added to every sample's level when the working set does not fit
};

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
    /// True when the page table stacks every level of a file along z (`levels`), with
    /// residency feedback (`feedback`) and a level of detail per sample (`lod`); false for one
    /// level uploaded alone (page table of level 0 only, no feedback).
    bool stacked = false;
    std::vector<GpuLevel> levels;
    std::unique_ptr<GpuFeedback> feedback;
    LevelOfDetail lod;
    /// Bytes of GPU memory held: pool, page table, constants and feedback buffers.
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

/// Every brick of every level of `file` resident, with levels of detail and feedback buffers:
/// what the residency manager's frames must converge to. Throws GlError when it cannot fit.
GpuBrickedVolume uploadAllLevels(const BrkFile& file, const UploadOptions& options = {},
                                 double lodBias = 1.0);

/// Every Data brick of every level missing (a pool of one unused slot), with a request list
/// that holds every brick: one frame rendered over it lists exactly the bricks the view wants.
GpuBrickedVolume uploadNoneResident(const BrkFile& file, bool linearFilter = true,
                                    double lodBias = 1.0);

/// A whole volume in one 3D texture (at most the GL 3D-texture limit per axis).
struct GpuDenseVolume {
    VolumeDesc desc;
    gl::Texture texture;
};
GpuDenseVolume uploadDense(const DenseVolume& volume, bool linearFilter = true);

}  // namespace brickray
