// level_table.h (residency-internal): the stacked page table of a file's levels of detail, shared
// by uploadAllLevels() and the residency manager.
#pragma once

#include <map>
#include <vector>

#include <brickray/bricking/brk_file.h>
#include <brickray/core/gl.h>
#include <brickray/residency/gpu_volume.h>

namespace brickray::detail {

/// Every level of `file` with its place in the stacked page table, its first brick id and its
/// Data bricks (the only bricks with ids).
std::vector<GpuLevel> planLevels(const BrkFile& file);

/// The values of Constant and Empty bricks, deduplicated by bit pattern, in the order of the
/// constant-value texture.
struct ConstantValues {
    std::vector<float> values;
    std::map<uint32_t, uint32_t> index;  ///< float bits -> index in values
    /// The constant page-table entry of `value` (appended when new).
    uint32_t entry(float value);
};

/// Every brick's initial entry, compacted: Constant for Constant and Empty bricks (an Empty
/// brick stands for its value, the background) or, for Data, Missing with the brick's id
/// (planLevels' order).
PageDirectory initialEntries(const BrkFile& file, const std::vector<GpuLevel>& levels,
                             ConstantValues& constants);

/// A GPU volume of every level of `file` with its stacked page table filled by
/// initialEntries() (not yet uploaded) and its constants uploaded; no pool, no feedback.
GpuBrickedVolume stackedVolume(const BrkFile& file);

/// Brick ids over all levels: the Data bricks.
size_t brickIdCount(const std::vector<GpuLevel>& levels);

/// The constant values in a BR_CONSTANTS_WIDTH-wide texture of the atlas format.
gl::Texture uploadConstants(const std::vector<float>& values, VoxelType type);

/// Bytes uploadConstants() allocates for `count` values.
size_t constantsBytes(size_t count, VoxelType type);

/// The page-table coordinates of brick `index` of `level`.
glm::ivec3 pageCoord(const GpuLevel& level, size_t index);

}  // namespace brickray::detail
