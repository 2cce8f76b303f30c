/// @file brick_pool.h
/// The GPU brick pool: one 3D-texture atlas cut into slots of (B+2A)^3 texels, in the volume's
/// storage format, and the per-level page table that maps brick coordinates to slots.
#pragma once

#include <cstdint>
#include <vector>

#include <brickray/core/gl.h>
#include <brickray/core/volume.h>

namespace brickray {

/// The texel format that holds a voxel type on the GPU (normalised for integer types).
gl::Format atlasFormat(VoxelType type);
/// Data value of a normalised texel value of 1 (255 for u8; 1 for f32).
double normalisedScale(VoxelType type);

/// A 3D-texture atlas of equal slots.
class BrickPool {
  public:
    /// A pool of at least `slotCount` slots of `slotEdge`^3 texels. Throws GlError when the
    /// atlas would exceed the GL 3D-texture size limit.
    BrickPool(int slotCount, int slotEdge, VoxelType type, bool linearFilter);

    /// Slots per axis of the largest near-cubic pool of at most `maxSlots` slots (0 in every
    /// axis when not even one fits the 3D-texture limit). A budgeted pool uses this.
    static glm::ivec3 arrangeAtMost(size_t maxSlots, int slotEdge);
    /// A pool of exactly `slotsPerAxis` slots per axis.
    BrickPool(glm::ivec3 slotsPerAxis, int slotEdge, VoxelType type, bool linearFilter);
    /// Bytes of one slot.
    static size_t slotBytes(int slotEdge, VoxelType type);

    int capacity() const { return capacity_; }
    int slotEdge() const { return slotEdge_; }
    glm::ivec3 slotsPerAxis() const { return slotsPerAxis_; }
    /// Slot coordinates (in slots) of slot index s.
    glm::ivec3 slotCoord(int slot) const;
    /// Uploads one brick payload (slotEdge^3 voxels of the storage type, x fastest).
    void upload(int slot, const uint8_t* payload);
    const gl::Texture& atlas() const { return atlas_; }
    size_t bytes() const { return atlas_.bytes(); }

  private:
    int capacity_ = 0;
    int slotEdge_ = 0;
    glm::ivec3 slotsPerAxis_{0};
    gl::Texture atlas_;
};

/// A page table: one 32-bit entry per brick (layout in br_shared.h), mirrored on the host.
class PageTable {
  public:
    explicit PageTable(glm::ivec3 gridDims);
    glm::ivec3 gridDims() const { return gridDims_; }
    void set(glm::ivec3 brick, uint32_t entry);
    uint32_t get(glm::ivec3 brick) const;
    /// Uploads the host mirror.
    void sync();
    const gl::Texture& texture() const { return texture_; }
    size_t bytes() const { return texture_.bytes(); }

    static uint32_t emptyEntry();
    static uint32_t constantEntry(uint32_t constantIndex);
    static uint32_t residentEntry(glm::ivec3 slotCoord);
    /// A Data brick that is not resident: its id, and whether it is known bad (never requested).
    static uint32_t missingEntry(uint32_t id, bool bad = false);

  private:
    glm::ivec3 gridDims_;
    std::vector<uint32_t> entries_;
    gl::Texture texture_;
};

}  // namespace brickray
