#include <brickray/bricking/region_minmax.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <brickray/core/error.h>

namespace brickray {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

void include(glm::vec2& mm, float v) {
    if (std::isnan(v)) return;
    mm.x = std::min(mm.x, v);
    mm.y = std::max(mm.y, v);
}

}  // namespace

RegionGrid::RegionGrid(glm::ivec3 volumeDims, int r) : regionSize(r) {
    if (r < 1 || (r & (r - 1)) != 0) throw InputError("region size must be a power of two");
    dims = (volumeDims + r - 1) / r;
    minMax.assign(size_t(dims.x) * size_t(dims.y) * size_t(dims.z), glm::vec2(kInf, -kInf));
}

void accumulateBrickRegions(const Brick& brick, glm::ivec3 b, const BrickLayout& layout, VoxelType type,
                            RegionGrid& grid) {
    int R = grid.regionSize, B = layout.brickSize, A = layout.apron, edge = layout.storedEdge();
    BR_CHECK_EQ(B % R, 0);
    BR_CHECK_GE(A, 1);
    int perBrick = B / R;
    for (int rz = 0; rz < perBrick; ++rz)
        for (int ry = 0; ry < perBrick; ++ry)
            for (int rx = 0; rx < perBrick; ++rx) {
                glm::ivec3 r = b * perBrick + glm::ivec3(rx, ry, rz);
                if (glm::any(glm::greaterThanEqual(r, grid.dims))) continue;
                glm::vec2 mm(kInf, -kInf);
                if (brick.kind == BrickKind::Constant) include(mm, brick.constant);
                if (brick.kind == BrickKind::Data) {
                    // Stored index of voxel v (interior index relative to the brick) is v + A.
                    glm::ivec3 lo = glm::ivec3(rx, ry, rz) * R - 1 + A, hi = lo + R + 1;
                    for (int z = lo.z; z <= hi.z; ++z)
                        for (int y = lo.y; y <= hi.y; ++y)
                            for (int x = lo.x; x <= hi.x; ++x)
                                include(mm, decodeVoxel(type, brick.payload.data(),
                                                        (size_t(z) * size_t(edge) + size_t(y)) * size_t(edge) +
                                                            size_t(x)));
                }
                grid.minMax[grid.index(r)] = mm;
            }
}

RegionGrid computeRegionMinMax(const BrickedVolume& volume, int regionSize) {
    RegionGrid grid(volume.layout.volumeDims, regionSize);
    for (size_t i = 0; i < volume.bricks.size(); ++i)
        accumulateBrickRegions(volume.bricks[i], volume.layout.brickCoord(i), volume.layout, volume.desc.type, grid);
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
