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
    /// A pool of exactly `slotsPerAxis` slots per axis. With `layers` in [1, slotsPerAxis.z) the
    /// atlas holds only the first `layers` z-layers of slots at first, and reserve() grows it
    /// as slots are taken (the residency manager: the first frame does not pay for a pool it
    /// has not filled); 0 allocates every slot now.
    BrickPool(glm::ivec3 slotsPerAxis, int slotEdge, VoxelType type, bool linearFilter,
              int layers = 0);
    /// Bytes of one slot.
    static size_t slotBytes(int slotEdge, VoxelType type);

    /// Slots of the arrangement, allocated or not.
    int capacity() const { return capacity_; }
    /// Slots the atlas holds now: the first allocatedSlots() slot indices.
    int allocatedSlots() const { return slotsPerAxis_.x * slotsPerAxis_.y * layers_; }
    /// Makes `slot` usable, growing the atlas when it is past allocatedSlots(): at least
    /// doubled, never past the arrangement, its contents kept (slot coordinates do not move,
    /// as z is the slowest axis). The old atlas is copied on the GPU when the new one fits in
    /// `spareBytes` (GPU bytes the caller may hold beyond the old atlas), otherwise through host
    /// memory after the old atlas is freed, so the GPU never holds more than the larger of
    /// old + new within `spareBytes`, or new alone. Returns the bytes held at the peak of the
    /// growth (0 when none was needed). Throws GlError when the driver refuses the larger atlas;
    /// the pool keeps its size and contents then (see capAtAllocated).
    uint64_t reserve(int slot, uint64_t spareBytes);
    /// Ends growth: the capacity becomes the slots allocated now (after a refused reserve).
    void capAtAllocated();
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
    int layers_ = 0;  ///< z-layers of slots the atlas holds
    int slotEdge_ = 0;
    glm::ivec3 slotsPerAxis_{0};
    VoxelType type_ = VoxelType::U8;
    bool linearFilter_ = false;
    gl::Texture atlas_;
};

}  // namespace brickray
