/// @file brk_file_regions.cpp
/// Region grids from a format-3 file: only Data bricks store regions, at the file's R, so a
/// grid over a level's box is built from the brick table, brick by brick, straight at the size
/// the caller asks for. An Empty or Constant brick fills the output regions it covers with its
/// constant (one merge per output region, not one per stored region), a Data brick merges its
/// (B/R)^3 stored regions into the output regions they fall in. Memory is the result's; time is
/// the bricks plus the stored regions plus the output regions. Merging is order-free
/// (mergeRange), so the result is bit for bit what coarsening the grid at R gives.
#include <brickray/bricking/brk_file.h>

#include <algorithm>

#include <brickray/core/error.h>

#include "brk_slabs.h"

namespace brickray {

std::span<const glm::vec2> BrkFile::dataBrickRegions(int level, size_t brickIndex) const {
    const brk::BrickRecord& r = record(level, brickIndex);
    if (r.kind != uint8_t(BrickKind::Data))
        throw InputError(path_ + ": brick " + std::to_string(brickIndex) + " of level " +
                         std::to_string(level) + " is not a Data brick (it stores no regions)");
    const size_t perBrick = size_t(brk::regionsPerBrick(metadata_.brickSize, metadata_.regionSize));
    return {levels_[size_t(level)].dataRegions.data() + size_t(r.regionBlock) * perBrick, perBrick};
}

void BrkFile::mergeBrickRegions(int level, size_t brickIndex, RegionGrid& grid) const {
    const BrickLayout& lay = levels_[size_t(level)].layout;
    const brk::BrickRecord& r = levels_[size_t(level)].records[brickIndex];
    const int R = metadata_.regionSize, perBrick = lay.brickSize / R, f = grid.regionSize / R;
    // Stored regions of the brick that lie inside the box at R: [first, last].
    const glm::ivec3 storedDims = (lay.volumeDims + R - 1) / R;
    const glm::ivec3 first = lay.brickCoord(brickIndex) * perBrick;
    const glm::ivec3 last = glm::min(first + perBrick, storedDims) - 1;
    if (r.kind != uint8_t(BrickKind::Data)) {
        const glm::vec2 value = brk::constantRegion(r.constant);
        const glm::ivec3 lo = first / f, hi = last / f;
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x)
                    mergeRange(grid.minMax[grid.index({x, y, z})], value);
        return;
    }
    const std::span<const glm::vec2> stored = dataBrickRegions(level, brickIndex);
    for (int z = first.z; z <= last.z; ++z)
        for (int y = first.y; y <= last.y; ++y)
            for (int x = first.x; x <= last.x; ++x) {
                const glm::ivec3 local = glm::ivec3(x, y, z) - first;
                const size_t s =
                    (size_t(local.z) * size_t(perBrick) + size_t(local.y)) * size_t(perBrick) +
                    size_t(local.x);
                mergeRange(grid.minMax[grid.index(glm::ivec3(x, y, z) / f)], stored[s]);
            }
}

RegionGrid BrkFile::regionGrid(int level, int regionSize) const {
    const BrickLayout& lay = layout(level);  // throws for a level the file does not have
    const int R = metadata_.regionSize;
    if (regionSize < R || regionSize % R != 0)
        throw InputError(path_ + ": region size " + std::to_string(regionSize) +
                         " is not a multiple of the file's " + std::to_string(R));
    RegionGrid grid(lay.volumeDims, regionSize);  // throws unless a power of two
    for (size_t i = 0; i < lay.brickCount(); ++i) mergeBrickRegions(level, i, grid);
    return grid;
}

}  // namespace brickray
