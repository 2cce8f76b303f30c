#include <brickray/bricking/region_minmax.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include <brickray/core/error.h>

#include "brk_slabs.h"
#include "storage_type.h"

namespace brickray {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

void include(glm::vec2& mm, float v) {
    if (std::isnan(v)) return;
    mm.x = std::min(mm.x, v);
    mm.y = std::max(mm.y, v);
}

}  // namespace

glm::ivec3 RegionGrid::dimsFor(glm::ivec3 volumeDims, int r) {
    if (r < 1 || (r & (r - 1)) != 0) throw InputError("region size must be a power of two");
    return (volumeDims + r - 1) / r;
}

RegionGrid::RegionGrid(glm::ivec3 volumeDims, int r) : regionSize(r) {
    dims = dimsFor(volumeDims, r);
    minMax.assign(size_t(dims.x) * size_t(dims.y) * size_t(dims.z), glm::vec2(kInf, -kInf));
}

namespace brk {
namespace {

/// Float voxels: NaN is skipped and the order of comparisons (z, y, x) decides the sign of a
/// zero extreme, so every region reads its (R+2)^3 voxels in that order.
void floatRegion(const float* stored, const BrickLayout& layout, glm::ivec3 lo, int R,
                 glm::vec2& mm) {
    glm::ivec3 hi = lo + R + 1;
    for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x) include(mm, stored[layout.storedIndex({x, y, z})]);
}

/// Integer voxels: min and max are exact and order-free, so they are taken separably: over
/// the (R+2) planes of a region layer (whole planes, element by element: vectorised), then
/// over the rows of each region row, then along x.
template <typename T>
class IntegerRegions {
  public:
    /// Starts on a brick's stored block (buffers are reused from brick to brick).
    void reset(const T* stored, int edge) {
        stored_ = stored, edge_ = size_t(edge);
        zMin_.resize(edge_ * edge_), zMax_.resize(edge_ * edge_);
        yMin_.resize(edge_), yMax_.resize(edge_);
    }
    /// Stored planes [z0, z0 + n) reduced into the layer buffers.
    void reduceLayer(int z0, int n) {
        const size_t plane = edge_ * edge_;
        reduceRuns(stored_ + size_t(z0) * plane, stored_ + size_t(z0) * plane, plane, n,
                   zMin_.data(), zMax_.data());
    }
    /// Layer rows [y0, y0 + n) reduced into the row buffers.
    void reduceRows(int y0, int n) {
        const size_t at = size_t(y0) * edge_;
        reduceRuns(zMin_.data() + at, zMax_.data() + at, edge_, n, yMin_.data(), yMax_.data());
    }
    /// min/max of row entries [x0, x0 + n).
    glm::vec2 reduceX(int x0, int n) const {
        T mn = yMin_[size_t(x0)], mx = yMax_[size_t(x0)];
        for (size_t x = size_t(x0) + 1; x < size_t(x0 + n); ++x)
            mn = std::min(mn, yMin_[x]), mx = std::max(mx, yMax_[x]);
        return {float(mn), float(mx)};
    }

  private:
    /// Element-wise min over n runs of `length` values starting at `mins` (max: at `maxs`),
    /// one after the other. Local restrict pointers, so that the compiler vectorises it (the
    /// members would be reloaded through the thread_local on every element).
    static void reduceRuns(const T* mins, const T* maxs, size_t length, int n, T* __restrict outMin,
                           T* __restrict outMax) {
        std::copy(mins, mins + length, outMin);
        std::copy(maxs, maxs + length, outMax);
        for (int k = 1; k < n; ++k) {
            const T* __restrict mn = mins + size_t(k) * length;
            const T* __restrict mx = maxs + size_t(k) * length;
            for (size_t i = 0; i < length; ++i) {
                outMin[i] = std::min(outMin[i], mn[i]);
                outMax[i] = std::max(outMax[i], mx[i]);
            }
        }
    }

    const T* stored_ = nullptr;
    size_t edge_ = 0;
    std::vector<T> zMin_, zMax_, yMin_, yMax_;
};

template <typename T>
void dataRegions(const T* stored, glm::ivec3 b, const BrickLayout& layout, RegionGrid& grid) {
    const int R = grid.regionSize, A = layout.apron, perBrick = layout.brickSize / R;
    // Regions of this brick inside the grid (edge bricks have fewer).
    const glm::ivec3 count = glm::clamp(grid.dims - b * perBrick, 0, perBrick);
    // Stored index of interior voxel v is v + A; region r reads r*R - 1 .. r*R + R.
    if constexpr (std::is_floating_point_v<T>) {
        for (int rz = 0; rz < count.z; ++rz)
            for (int ry = 0; ry < count.y; ++ry)
                for (int rx = 0; rx < count.x; ++rx) {
                    glm::vec2 mm(kInf, -kInf);
                    floatRegion(stored, layout, glm::ivec3(rx, ry, rz) * R - 1 + A, R, mm);
                    grid.minMax[grid.index(b * perBrick + glm::ivec3(rx, ry, rz))] = mm;
                }
    } else {
        thread_local IntegerRegions<T> regions;
        regions.reset(stored, layout.storedEdge());
        for (int rz = 0; rz < count.z; ++rz) {
            regions.reduceLayer(rz * R - 1 + A, R + 2);
            for (int ry = 0; ry < count.y; ++ry) {
                regions.reduceRows(ry * R - 1 + A, R + 2);
                for (int rx = 0; rx < count.x; ++rx)
                    grid.minMax[grid.index(b * perBrick + glm::ivec3(rx, ry, rz))] =
                        regions.reduceX(rx * R - 1 + A, R + 2);
            }
        }
    }
}

}  // namespace

template <typename T>
void accumulateStoredRegions(BrickKind kind, float constant, const T* stored, glm::ivec3 b,
                             const BrickLayout& layout, RegionGrid& grid) {
    const int R = grid.regionSize, B = layout.brickSize;
    BR_CHECK_EQ(B % R, 0);
    BR_CHECK_GE(layout.apron, 1);
    if (kind == BrickKind::Data) return dataRegions(stored, b, layout, grid);
    // Empty bricks stand for their value (the background) exactly as Constant bricks do.
    glm::vec2 mm(kInf, -kInf);
    include(mm, constant);
    const int perBrick = B / R;
    const glm::ivec3 count = glm::clamp(grid.dims - b * perBrick, 0, perBrick);
    for (int rz = 0; rz < count.z; ++rz)
        for (int ry = 0; ry < count.y; ++ry)
            for (int rx = 0; rx < count.x; ++rx)
                grid.minMax[grid.index(b * perBrick + glm::ivec3(rx, ry, rz))] = mm;
}

template void accumulateStoredRegions<uint8_t>(BrickKind, float, const uint8_t*, glm::ivec3,
                                               const BrickLayout&, RegionGrid&);
template void accumulateStoredRegions<uint16_t>(BrickKind, float, const uint16_t*, glm::ivec3,
                                                const BrickLayout&, RegionGrid&);
template void accumulateStoredRegions<int16_t>(BrickKind, float, const int16_t*, glm::ivec3,
                                               const BrickLayout&, RegionGrid&);
template void accumulateStoredRegions<float>(BrickKind, float, const float*, glm::ivec3,
                                             const BrickLayout&, RegionGrid&);

}  // namespace brk

namespace {

/// A payload's voxels as T (memcpy: the payload is bytes).
template <typename T>
void accumulatePayloadRegions(const Brick& brick, glm::ivec3 b, const BrickLayout& layout,
                              RegionGrid& grid) {
    thread_local std::vector<T> typed;
    if (brick.kind == BrickKind::Data) {
        BR_CHECK_EQ(brick.payload.size(), layout.storedVoxels() * sizeof(T));
        typed.resize(layout.storedVoxels());
        std::memcpy(typed.data(), brick.payload.data(), brick.payload.size());
    }
    brk::accumulateStoredRegions<T>(brick.kind, brick.constant, typed.data(), b, layout, grid);
}

}  // namespace

void accumulateBrickRegions(const Brick& brick, glm::ivec3 b, const BrickLayout& layout,
                            VoxelType type, RegionGrid& grid) {
    brk::withStorageType(
        type, [&](auto t) { accumulatePayloadRegions<decltype(t)>(brick, b, layout, grid); });
}

RegionGrid computeRegionMinMax(const BrickedVolume& volume, int regionSize) {
    RegionGrid grid(volume.layout.volumeDims, regionSize);
    for (size_t i = 0; i < volume.bricks.size(); ++i)
        accumulateBrickRegions(volume.bricks[i], volume.layout.brickCoord(i), volume.layout,
                               volume.desc.type, grid);
    return grid;
}

RegionGrid computeRegionMinMaxDense(const DenseVolume& volume, int regionSize) {
    RegionGrid grid(volume.dims(), regionSize);
    for (int rz = 0; rz < grid.dims.z; ++rz)
        for (int ry = 0; ry < grid.dims.y; ++ry)
            for (int rx = 0; rx < grid.dims.x; ++rx) {
                glm::ivec3 lo = glm::ivec3(rx, ry, rz) * regionSize - 1, hi = lo + regionSize + 1;
                glm::vec2 mm(kInf, -kInf);
                for (int z = lo.z; z <= hi.z; ++z)
                    for (int y = lo.y; y <= hi.y; ++y)
                        for (int x = lo.x; x <= hi.x; ++x) include(mm, volume.clampedAt({x, y, z}));
                grid.minMax[grid.index({rx, ry, rz})] = mm;
            }
    return grid;
}

}  // namespace brickray
