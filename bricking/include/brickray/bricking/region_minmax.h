/// @file region_minmax.h
/// Per-region value ranges: for each region of R^3 voxels (R a power of two dividing the brick
/// size), the min and max of every voxel that a sample inside the region can touch: the region
/// plus a one-voxel border. That covers trilinear filtering and the tetrahedron gradient with
/// offsets of at most half a voxel. The GPU turns these grids into occupancy for any transfer
/// function without reading a voxel.
#pragma once

#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/bricking/bricker.h>

namespace brickray {

/// min/max per region, x fastest. A region with no value (only NaN voxels, or beyond the
/// volume) holds (+inf, -inf), which no transfer function makes occupied; the regions of an
/// Empty brick hold its value, as a Constant brick's do.
struct RegionGrid {
    glm::ivec3 dims{0};  ///< regions per axis: ceil(volume dims / R)
    int regionSize = 8;  ///< R
    std::vector<glm::vec2> minMax;

    RegionGrid() = default;
    /// A grid for a volume of `volumeDims` with every region empty. Throws InputError unless
    /// R is a power of two.
    RegionGrid(glm::ivec3 volumeDims, int regionSize);
    /// The dims such a grid has, without allocating it. Throws InputError unless R is a power
    /// of two.
    static glm::ivec3 dimsFor(glm::ivec3 volumeDims, int regionSize);
    size_t index(glm::ivec3 r) const {
        return (size_t(r.z) * size_t(dims.y) + size_t(r.y)) * size_t(dims.x) + size_t(r.x);
    }
};

/// Widens `into` by `range`: the smaller min and the larger max, -0 below +0, so that the
/// result does not depend on the order in which ranges are merged.
inline void mergeRange(glm::vec2& into, glm::vec2 range) {
    if (range.x < into.x || (range.x == into.x && std::signbit(range.x))) into.x = range.x;
    if (range.y > into.y || (range.y == into.y && !std::signbit(range.y))) into.y = range.y;
}

/// Writes the regions of one brick into `grid` (R must divide the brick size and the apron must
/// be at least 1). Regions beyond the volume are not written.
void accumulateBrickRegions(const Brick& brick, glm::ivec3 brickCoord, const BrickLayout& layout,
                            VoxelType type, RegionGrid& grid);

/// The region grid of a whole bricked volume.
RegionGrid computeRegionMinMax(const BrickedVolume& volume, int regionSize);

/// Brute force from the dense volume (the oracle of the tests).
RegionGrid computeRegionMinMaxDense(const DenseVolume& volume, int regionSize);

}  // namespace brickray
