/// @file brick_pool.h
/// The GPU brick pool: one 3D-texture atlas cut into slots of (B+2A)^3 texels, in the volume's
/// storage format. The page table that maps bricks to slots is page_table.h.
#pragma once

#include <cstddef>
#include <cstdint>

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
    /// axis when not even one fits a 3D texture of `max3DTextureSize` texels per axis). A
    /// budgeted pool uses this (pool_plan.h); it needs no GL context.
    static glm::ivec3 arrangeAtMost(size_t maxSlots, int slotEdge, int max3DTextureSize);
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

}  // namespace brickray
