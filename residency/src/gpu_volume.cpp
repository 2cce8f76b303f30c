#include <brickray/residency/gpu_volume.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <numeric>
#include <random>

#include <br_shared.h>

namespace brickray {
namespace {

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

}  // namespace

size_t GpuBrickedVolume::gpuBytes() const {
    return pool->bytes() + pageTable->bytes() + constants.bytes();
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
    std::map<uint32_t, uint32_t> constantIndex;  // float bits -> index
    std::vector<float> constants;
    for (size_t i = 0; i < volume.bricks.size(); ++i) {
        const Brick& brick = volume.bricks[i];
        glm::ivec3 b = volume.layout.brickCoord(i);
        if (brick.kind == BrickKind::Data) {
            int slot = slots[size_t(gpu.residentBricks++)];
            gpu.pool->upload(slot, brick.payload.data());
            gpu.pageTable->set(b, PageTable::residentEntry(gpu.pool->slotCoord(slot)));
        } else if (brick.kind == BrickKind::Constant) {
            uint32_t bits;
            std::memcpy(&bits, &brick.constant, sizeof bits);
            auto [it, added] = constantIndex.emplace(bits, uint32_t(constants.size()));
            if (added) constants.push_back(brick.constant);
            gpu.pageTable->set(b, PageTable::constantEntry(it->second));
            ++gpu.constantBricks;
        } else {
            ++gpu.emptyBricks;
        }
    }
    gpu.pageTable->sync();
    gpu.constants = uploadConstants(constants, volume.desc.type);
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
