// The slab-by-slab parts that the .brk writer and the verifier share, so that verify
// recomputes exactly what the writer computed: the window of z-planes of a level, cutting one
// brick's stored block (interior + apron, clamped at the border) out of it, and the 2x2x2
// downsampler that turns level k planes into level k+1 planes as they pass.
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/bricking/brick_layout.h>
#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_format.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/volume.h>

#include "large_buffer.h"

namespace brickray::brk {

/// ceil(dims / 2) per axis: the dims of the next level.
glm::ivec3 halveDims(glm::ivec3 dims);

/// Rounds and clamps values to what the storage type holds (what encodeVoxels then
/// decodeVoxel would give), so that level k+1 is computed from level k as stored. No-op for f32.
void quantize(VoxelType type, float* values, size_t count);

/// Planes [begin, end) of a level brick row needs: its interior planes plus A apron planes on
/// each side, clamped to the volume.
int rowPlanesBegin(const BrickLayout& layout, int brickRow);
int rowPlanesEnd(const BrickLayout& layout, int brickRow);

/// The regions of one brick row as a grid of their own: the level's X and Y, the row's
/// interior planes in z (its z = 0 is the row's first region plane).
RegionGrid rowRegionGrid(const BrickLayout& layout, int brickRow, int regionSize);
/// Brick `i` of a row (0 first) as coordinates in that row's grid (z = 0).
glm::ivec3 rowBrick(const BrickLayout& layout, size_t i);
/// Appends the (B/R)^3 regions one Data brick stores (brk::regionsPerBrick, x fastest) from
/// its row's grid: (+inf, -inf) for those beyond the grid (past the level's box).
void appendBrickRegions(const RegionGrid& rowGrid, glm::ivec3 brickInRow, int brickSize,
                        std::vector<glm::vec2>& out);
/// The region of an Empty or Constant brick of value `constant`: (c, c), or (+inf, -inf) for
/// NaN (a region with no value).
glm::vec2 constantRegion(float constant);

/// The z-planes [zBegin(), zEnd()) of one level in a ring of `capacityPlanes` planes of X*Y
/// voxels of type T (and of active flags for sparse sources), appended in increasing z and
/// dropped once no brick row needs them. A ring, not a shifting buffer, so that planes can be
/// appended (e.g. read ahead on another thread) while the planes in use stay where they are.
/// The writer keeps voxels in their storage type (1 to 4 bytes); verify keeps floats.
/// A window may hold only the rows [rowBegin, rowEnd) of each plane (a band, for volumes whose
/// planes are too wide for memory): plane(z) then starts at row rowBegin.
template <typename T>
class PlaneWindow {
  public:
    PlaneWindow(glm::ivec3 dims, int capacityPlanes, bool withMask)
        : PlaneWindow(dims, capacityPlanes, withMask, 0, dims.y) {}
    PlaneWindow(glm::ivec3 dims, int capacityPlanes, bool withMask, int rowBegin, int rowEnd)
        : dims_(dims),
          rowBegin_(rowBegin),
          rowEnd_(rowEnd),
          planeVoxels_(size_t(dims.x) * size_t(rowEnd - rowBegin)),
          capacity_(capacityPlanes) {
        values_.reserve(size_t(capacity_) * planeVoxels_);  // not zeroed: written before read
        if (withMask) mask_.resize(size_t(capacity_) * planeVoxels_);
    }

    /// The level's dims (the whole plane's, also for a band).
    glm::ivec3 dims() const { return dims_; }
    int rowBegin() const { return rowBegin_; }
    int rowEnd() const { return rowEnd_; }
    int zBegin() const { return zBegin_; }
    int zEnd() const { return zEnd_; }
    bool hasMask() const { return !mask_.empty(); }
    size_t planeVoxels() const { return planeVoxels_; }
    const T* plane(int z) const { return values_.data() + slot(z) * planeVoxels_; }
    const uint8_t* maskPlane(int z) const { return mask_.data() + slot(z) * planeVoxels_; }
    /// Room for plane z >= zEnd() (the ring must have space for it); commit() makes planes
    /// part of the window. Consecutive planes are contiguous until the ring wraps:
    /// contiguousFrom(z) says how many.
    T* values(int z) { return values_.data() + slot(z) * planeVoxels_; }
    uint8_t* mask(int z) { return mask_.empty() ? nullptr : mask_.data() + slot(z) * planeVoxels_; }
    int contiguousFrom(int z) const { return capacity_ - int(slot(z)); }
    bool hasRoomUpTo(int zLast) const { return zLast - zBegin_ < capacity_; }
    void commit(int count) { zEnd_ += count; }
    /// Forgets planes below z.
    void dropBelow(int z) { zBegin_ = std::max(zBegin_, std::min(z, zEnd_)); }

  private:
    size_t slot(int z) const { return size_t(z % capacity_); }

    glm::ivec3 dims_;
    int rowBegin_, rowEnd_;
    size_t planeVoxels_;
    int capacity_;
    int zBegin_ = 0, zEnd_ = 0;
    LargeBuffer<T> values_;
    std::vector<uint8_t> mask_;
};

/// Calls cutRow() for each brick row from `nextRow` on whose planes the window holds, in z
/// order, then advances `nextRow` and drops the planes that no later row needs.
/// Window: a PlaneWindow or a TiledWindow.
template <typename Window, typename CutRow>
void forEachCompleteRow(const BrickLayout& layout, Window& window, int& nextRow, CutRow&& cutRow) {
    const int rows = layout.gridDims().z;
    while (nextRow < rows && window.zEnd() >= rowPlanesEnd(layout, nextRow)) {
        cutRow();
        ++nextRow;
        if (nextRow < rows) window.dropBelow(rowPlanesBegin(layout, nextRow));
    }
}

/// Writes the storedEdge()^3 voxels of brick b (x fastest) from the window, clamping
/// coordinates to the volume; the window must hold rowPlanesBegin..End of b's row (and, for a
/// band, the rows of b's stored block, clamped). Returns
/// whether any stored voxel is active (true without a mask). T: uint8_t, uint16_t, int16_t,
/// float.
template <typename T>
bool gatherBrick(const PlaneWindow<T>& window, const BrickLayout& layout, glm::ivec3 b, T* out);

/// True when all `count` values have the bits of the first (NaN compares by bits).
template <typename T>
bool allSameBits(const T* values, size_t count);

/// Writes the regions of one brick (its stored voxels, in the storage type T; float for f32)
/// into `grid`, exactly what accumulateBrickRegions() writes for the brick. `stored` is only
/// read for Data bricks.
template <typename T>
void accumulateStoredRegions(BrickKind kind, float constant, const T* stored, glm::ivec3 b,
                             const BrickLayout& layout, RegionGrid& grid);

/// Level k planes in, level k+1 planes out. Voxel (i,j,k) of level k+1 filters the level-k
/// voxels {2i,2i+1} x {2j,2j+1} x {2k,2k+1} that lie inside level k (the block is cropped at
/// an odd border), ignoring NaN (all NaN gives NaN); mean = float(double sum in z,y,x order /
/// count). The result is quantized to the storage type `type`. Active flags are OR'ed.
/// T is the type the planes hold: the storage type itself (integer sums are exact, so they
/// are taken in integers; the result is what the float computation gives), or float.
template <typename T>
class Downsampler {
  public:
    Downsampler(glm::ivec3 fineDims, LodFilter filter, VoxelType type, bool withMask);

    glm::ivec3 coarseDims() const { return coarseDims_; }
    /// Feeds fine plane z (in increasing order). Returns true when coarse plane z / 2 is
    /// complete; it is then in coarse() / coarseMask() until the next push.
    bool push(int z, const T* plane, const uint8_t* mask);
    const T* coarse() const { return out_.data(); }
    const uint8_t* coarseMask() const { return outMask_.data(); }

  private:
    static constexpr bool kFloat = std::is_floating_point_v<T>;
    void accumulateRow(int cy, const T* plane, const uint8_t* mask);
    void emitRow(int cy, int planes);

    glm::ivec3 fineDims_, coarseDims_;
    LodFilter filter_;
    VoxelType type_;
    std::vector<double> sum_;     // float mean: running sum per coarse voxel
    std::vector<float> max_;      // float max: running max per coarse voxel
    std::vector<uint8_t> count_;  // float: non-NaN values seen
    std::vector<int32_t> acc_;    // integer types: running sum or max per coarse voxel
    std::vector<uint8_t> active_;
    std::vector<T> out_;
    std::vector<uint8_t> outMask_;
};

}  // namespace brickray::brk
