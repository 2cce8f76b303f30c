#include <brickray/residency/gpu_volume.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <string>

#include <br_shared.h>
#include <brickray/core/error.h>

#include "level_table.h"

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
        level.firstId = uint32_t(id);
        z += level.grid.z;
        id += file.layout(k).brickCount();
        levels.push_back(level);
    }
    if (id > shared::BR_MISSING_ID_MASK)
        throw InputError(file.path() + ": " + std::to_string(id) +
                         " bricks exceed the page table's brick ids");
    return levels;
}

glm::ivec3 stackedPageDims(const std::vector<GpuLevel>& levels) {
    glm::ivec3 dims(1, 1, 0);
    for (const GpuLevel& l : levels)
        dims = {std::max(dims.x, l.grid.x), std::max(dims.y, l.grid.y), dims.z + l.grid.z};
    return dims;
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

void initialEntries(const BrkFile& file, const std::vector<GpuLevel>& levels, PageTable& table,
                    ConstantValues& constants) {
    for (size_t k = 0; k < levels.size(); ++k) {
        size_t count = file.layout(int(k)).brickCount();
        for (size_t i = 0; i < count; ++i) {
            const brk::BrickRecord& r = file.record(int(k), i);
            glm::ivec3 p = pageCoord(levels[k], i);
            // Empty and Constant bricks alike stand for their value: the transfer function, not
            // the brick's kind, decides whether it is seen.
            if (BrickKind(r.kind) == BrickKind::Data)
                table.set(p, PageTable::missingEntry(levels[k].firstId + uint32_t(i)));
            else
                table.set(p, constants.entry(r.constant));
        }
    }
}

GpuBrickedVolume stackedVolume(const BrkFile& file) {
    GpuBrickedVolume gpu;
    gpu.desc = file.desc(0);
    gpu.layout = file.layout(0);
    gpu.levels = planLevels(file);
    gpu.pageTable = std::make_unique<PageTable>(stackedPageDims(gpu.levels));
    ConstantValues constants;
    initialEntries(file, gpu.levels, *gpu.pageTable, constants);
    gpu.constants = uploadConstants(constants.values, gpu.desc.type);
    for (const BrkLevelInfo& l : file.metadata().levels) {
        gpu.constantBricks += int(l.constantBricks);
        gpu.emptyBricks += int(l.emptyBricks);
    }
    return gpu;
}

size_t brickIdCount(const BrkFile& file) {
    size_t ids = 0;
    for (int k = 0; k < file.levelCount(); ++k) ids += file.layout(k).brickCount();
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

using detail::uploadConstants;

std::pair<int, size_t> locateBrick(const std::vector<GpuLevel>& levels, uint32_t id) {
    int level = 0;
    for (size_t k = 1; k < levels.size(); ++k)
        if (levels[k].firstId <= id) level = int(k);
    return {level, size_t(id - levels[size_t(level)].firstId)};
}

namespace {
/// Bytes of a storage buffer the shader binds whole, checked against the GL limit first.
size_t storageBytes(size_t bytes, const char* what) {
    size_t limit = gl::maxStorageBlockBytes();
    if (bytes > limit)
        throw GlError(std::string("the ") + what + " need " + std::to_string(bytes >> 20) +
                      " MiB, over this GPU's shader storage block limit of " +
                      std::to_string(limit >> 20) + " MiB");
    return bytes;
}
}  // namespace

GpuFeedback::GpuFeedback(int requests, size_t brickIds, int slots)
    : lists(storageBytes((2 + size_t(requests) + size_t(slots)) * sizeof(uint32_t),
                         "residency feedback lists")),
      requestStamps(storageBytes(std::max<size_t>(brickIds, 1) * sizeof(uint32_t),
                                 "request stamps (one per brick of every level)")),
      usedStamps(storageBytes(size_t(std::max(slots, 1)) * sizeof(uint32_t), "used-slot stamps")),
      requestCapacity(requests),
      usedCapacity(slots) {}

void GpuFeedback::resetCounters() {
    uint32_t zero[2] = {0, 0};
    lists.upload(0, sizeof zero, zero);
}

size_t GpuBrickedVolume::gpuBytes() const {
    return pool->bytes() + pageTable->bytes() + constants.bytes() +
           (feedback ? feedback->bytes() : 0);
}

GpuBrickedVolume uploadAllLevels(const BrkFile& file, const UploadOptions& options,
                                 double lodBias) {
    GpuBrickedVolume gpu = detail::stackedVolume(file);
    size_t data = 0;
    for (const BrkLevelInfo& l : file.metadata().levels) data += l.dataBricks;
    gpu.pool = std::make_unique<BrickPool>(int(data), gpu.layout.storedEdge(), gpu.desc.type,
                                           options.linearFilter);
    std::vector<int> slots(size_t(gpu.pool->capacity()));
    std::iota(slots.begin(), slots.end(), 0);
    if (options.slotShuffleSeed != 0)
        std::shuffle(slots.begin(), slots.end(), std::mt19937(options.slotShuffleSeed));
    for (int k = 0; k < file.levelCount(); ++k)
        for (size_t i = 0; i < file.layout(k).brickCount(); ++i) {
            if (BrickKind(file.record(k, i).kind) != BrickKind::Data) continue;
            Brick brick = file.readBrick(k, i);
            int slot = slots[size_t(gpu.residentBricks++)];
            gpu.pool->upload(slot, brick.payload.data());
            gpu.pageTable->set(detail::pageCoord(gpu.levels[size_t(k)], i),
                               PageTable::residentEntry(gpu.pool->slotCoord(slot)));
        }
    gpu.pageTable->sync();
    gpu.feedback =
        std::make_unique<GpuFeedback>(1024, detail::brickIdCount(file), gpu.pool->capacity());
    gpu.feedback->lodBias = lodBias;
    return gpu;
}

GpuBrickedVolume uploadAll(const BrickedVolume& volume, const UploadOptions& options) {
    GpuBrickedVolume gpu;
    gpu.desc = volume.desc;
    gpu.layout = volume.layout;
    int dataBricks = int(std::count_if(volume.bricks.begin(), volume.bricks.end(),
                                       [](const Brick& b) { return b.kind == BrickKind::Data; }));
    gpu.pool = std::make_unique<BrickPool>(dataBricks, volume.layout.storedEdge(), volume.desc.type,
                                           options.linearFilter);
    gpu.pageTable = std::make_unique<PageTable>(volume.layout.gridDims());

    std::vector<int> slots(size_t(gpu.pool->capacity()));
    std::iota(slots.begin(), slots.end(), 0);
    if (options.slotShuffleSeed != 0) {
        std::mt19937 rng(options.slotShuffleSeed);
        std::shuffle(slots.begin(), slots.end(), rng);
    }
    detail::ConstantValues constants;
    for (size_t i = 0; i < volume.bricks.size(); ++i) {
        const Brick& brick = volume.bricks[i];
        glm::ivec3 b = volume.layout.brickCoord(i);
        if (brick.kind == BrickKind::Data) {
            int slot = slots[size_t(gpu.residentBricks++)];
            gpu.pool->upload(slot, brick.payload.data());
            gpu.pageTable->set(b, PageTable::residentEntry(gpu.pool->slotCoord(slot)));
            continue;
        }
        gpu.pageTable->set(b, constants.entry(brick.constant));
        ++(brick.kind == BrickKind::Constant ? gpu.constantBricks : gpu.emptyBricks);
    }
    gpu.pageTable->sync();
    gpu.constants = uploadConstants(constants.values, volume.desc.type);
    return gpu;
}

GpuBrickedVolume uploadNoneResident(const BrkFile& file, bool linearFilter, double lodBias) {
    GpuBrickedVolume gpu = detail::stackedVolume(file);
    gpu.pool = std::make_unique<BrickPool>(glm::ivec3(1), gpu.layout.storedEdge(), gpu.desc.type,
                                           linearFilter);
    gpu.pageTable->sync();
    size_t ids = detail::brickIdCount(file);
    gpu.feedback = std::make_unique<GpuFeedback>(int(std::max<size_t>(ids, 1)), ids, 1);
    gpu.feedback->lodBias = lodBias;
    return gpu;
}

GpuDenseVolume uploadDense(const DenseVolume& volume, bool linearFilter) {
    GpuDenseVolume gpu;
    gpu.desc = volume.desc();
    std::vector<uint8_t> bytes(volume.values().size() * voxelTypeSize(gpu.desc.type));
    encodeVoxels(gpu.desc.type, volume.values().data(), volume.values().size(), bytes.data());
    gpu.texture = gl::Texture(volume.dims(), atlasFormat(gpu.desc.type), linearFilter);
    gpu.texture.upload(glm::ivec3(0), volume.dims(), bytes.data());
    return gpu;
}

}  // namespace brickray
