// The stacked page table of a file's levels of detail: where each level sits, its brick ids,
// the initial entries and the constant values (level_table.h).
#include "level_table.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

#include <br_shared.h>
#include <brickray/core/error.h>

namespace brickray {
namespace detail {

std::vector<GpuLevel> planLevels(const BrkFile& file) {
    if (file.levelCount() > shared::BR_MAX_LEVELS)
        throw InputError(file.path() + ": " + std::to_string(file.levelCount()) +
                         " levels of detail; at most " + std::to_string(shared::BR_MAX_LEVELS) +
                         " are supported");
    std::vector<GpuLevel> levels;
    int z = 0;
    uint64_t id = 0;
    for (int k = 0; k < file.levelCount(); ++k) {
        GpuLevel level;
        level.dims = file.desc(k).dims;
        level.grid = file.layout(k).gridDims();
        level.pageZ = z;
        level.firstId = uint32_t(std::min<uint64_t>(id, shared::BR_MISSING_ID_MASK));
        size_t count = file.layout(k).brickCount();
        if (count > std::numeric_limits<uint32_t>::max())
            throw InputError(file.path() + ": level " + std::to_string(k) + " has " +
                             std::to_string(count) + " bricks; at most 2^32 are supported");
        for (size_t i = 0; i < count; ++i)
            if (BrickKind(file.record(k, i).kind) == BrickKind::Data)
                level.dataBricks.push_back(uint32_t(i));
        z += roundUpTo(level.grid.z, shared::BR_PAGE_BLOCK);  // no page block holds two levels
        id += level.dataBricks.size();
        levels.push_back(std::move(level));
    }
    if (id > uint64_t(shared::BR_MISSING_ID_MASK) + 1)
        throw InputError(file.path() + ": " + std::to_string(id) +
                         " stored bricks exceed the page table's brick ids");
    return levels;
}

glm::ivec3 pageCoord(const GpuLevel& level, size_t index) {
    size_t gx = size_t(level.grid.x), gy = size_t(level.grid.y);
    return {int(index % gx), int((index / gx) % gy), int(index / (gx * gy)) + level.pageZ};
}

uint32_t ConstantValues::entry(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    auto [it, added] = index.emplace(bits, uint32_t(values.size()));
    if (added) values.push_back(value);
    return PageTable::constantEntry(it->second);
}

PageDirectory initialEntries(const BrkFile& file, const std::vector<GpuLevel>& levels,
                             ConstantValues& constants) {
    std::vector<PageExtent> extents;
    for (const GpuLevel& l : levels) extents.push_back({l.grid, l.pageZ});
    // Every entry starts as the first non-Data brick's (the background, mostly), so that the
    // blocks stored are those where entries differ from it, not every block.
    uint32_t fill = PageTable::emptyEntry();
    for (size_t i = 0; i < file.layout(0).brickCount(); ++i)
        if (BrickKind(file.record(0, i).kind) != BrickKind::Data) {
            fill = constants.entry(file.record(0, i).constant);
            break;
        }
    PageDirectory table(std::move(extents), fill, shared::BR_PAGE_BLOCK);
    uint32_t id = 0;  // Data bricks' ids, in planLevels' order
    for (size_t k = 0; k < levels.size(); ++k) {
        size_t count = file.layout(int(k)).brickCount();
        for (size_t i = 0; i < count; ++i) {
            const brk::BrickRecord& r = file.record(int(k), i);
            glm::ivec3 p = pageCoord(levels[k], i);
            // Empty and Constant bricks alike stand for their value: the transfer function, not
            // the brick's kind, decides whether it is seen.
            if (BrickKind(r.kind) == BrickKind::Data)
                table.set(p, PageTable::missingEntry(id++));
            else
                table.set(p, constants.entry(r.constant));
        }
    }
    table.compact();
    return table;
}

GpuBrickedVolume stackedVolume(const BrkFile& file) {
    GpuBrickedVolume gpu;
    gpu.desc = file.desc(0);
    gpu.layout = file.layout(0);
    gpu.stacked = true;
    gpu.levels = planLevels(file);
    ConstantValues constants;
    gpu.pageTable = std::make_unique<PageTable>(initialEntries(file, gpu.levels, constants));
    gpu.constants = uploadConstants(constants.values, gpu.desc.type);
    for (const BrkLevelInfo& l : file.metadata().levels) {
        gpu.constantBricks += int(l.constantBricks);
        gpu.emptyBricks += int(l.emptyBricks);
    }
    return gpu;
}

size_t brickIdCount(const std::vector<GpuLevel>& levels) {
    size_t ids = 0;
    for (const GpuLevel& l : levels) ids += l.dataBricks.size();
    return ids;
}

size_t constantsBytes(size_t count, VoxelType type) {
    size_t width = size_t(shared::BR_CONSTANTS_WIDTH);
    size_t height = std::max<size_t>(1, (count + width - 1) / width);
    return width * height * gl::formatSize(atlasFormat(type));
}

/// Constant values, deduplicated by bit pattern, in a BR_CONSTANTS_WIDTH-wide texture of the
/// atlas format, so that a constant sample goes through the same format conversion as a texel.
gl::Texture uploadConstants(const std::vector<float>& values, VoxelType type) {
    int width = shared::BR_CONSTANTS_WIDTH;
    int height = std::max(1, int((values.size() + size_t(width) - 1) / size_t(width)));
    std::vector<float> padded(size_t(width) * size_t(height), 0.0f);
    std::copy(values.begin(), values.end(), padded.begin());
    std::vector<uint8_t> bytes(padded.size() * voxelTypeSize(type));
    encodeVoxels(type, padded.data(), padded.size(), bytes.data());
    gl::Texture tex({width, height, 1}, atlasFormat(type), false);
    tex.upload(glm::ivec3(0), {width, height, 1}, bytes.data());
    return tex;
}

}  // namespace detail

std::pair<int, size_t> locateBrick(const std::vector<GpuLevel>& levels, uint32_t id) {
    for (size_t k = 0; k < levels.size(); ++k) {
        const GpuLevel& l = levels[k];
        if (id >= l.firstId && id - l.firstId < l.dataBricks.size())
            return {int(k), size_t(l.dataBricks[id - l.firstId])};
    }
    BR_CHECK(false);  // an id no level has: ids come from the page table, which planLevels made
    return {0, 0};
}

}  // namespace brickray
