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

using detail::uploadConstants;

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
                                 "request stamps (one per stored brick of every level)")),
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

namespace {
/// The slot of each Data brick in upload order: slot n for the n-th, or a permutation with
/// `seed`, so that tests can show the image does not depend on where bricks land.
std::vector<int> slotOrder(int capacity, uint32_t seed) {
    std::vector<int> slots(static_cast<size_t>(capacity));
    std::iota(slots.begin(), slots.end(), 0);
    if (seed != 0) std::shuffle(slots.begin(), slots.end(), std::mt19937(seed));
    return slots;
}

/// Uploads a Data brick into the next slot of `order` and points its page entry there.
void uploadNext(GpuBrickedVolume& gpu, const std::vector<int>& order, glm::ivec3 page,
                const Brick& brick) {
    int slot = order[size_t(gpu.residentBricks++)];
    gpu.pool->upload(slot, brick.payload.data());
    gpu.pageTable->set(page, PageTable::residentEntry(gpu.pool->slotCoord(slot)));
}
}  // namespace

GpuBrickedVolume uploadAllLevels(const BrkFile& file, const UploadOptions& options,
                                 double lodBias) {
    GpuBrickedVolume gpu = detail::stackedVolume(file);
    size_t data = 0;
    for (const BrkLevelInfo& l : file.metadata().levels) data += l.dataBricks;
    gpu.pool = std::make_unique<BrickPool>(int(data), gpu.layout.storedEdge(), gpu.desc.type,
                                           options.linearFilter);
    std::vector<int> order = slotOrder(gpu.pool->capacity(), options.slotShuffleSeed);
    for (int k = 0; k < file.levelCount(); ++k)
        for (size_t i = 0; i < file.layout(k).brickCount(); ++i)
            if (BrickKind(file.record(k, i).kind) == BrickKind::Data)
                uploadNext(gpu, order, detail::pageCoord(gpu.levels[size_t(k)], i),
                           file.readBrick(k, i));
    gpu.pageTable->sync();
    gpu.feedback =
        std::make_unique<GpuFeedback>(1024, detail::brickIdCount(gpu.levels), gpu.pool->capacity());
    gpu.lod.bias = lodBias;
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
    std::vector<int> order = slotOrder(gpu.pool->capacity(), options.slotShuffleSeed);
    detail::ConstantValues constants;
    for (size_t i = 0; i < volume.bricks.size(); ++i) {
        const Brick& brick = volume.bricks[i];
        glm::ivec3 b = volume.layout.brickCoord(i);
        if (brick.kind == BrickKind::Data) {
            uploadNext(gpu, order, b, brick);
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
    size_t ids = detail::brickIdCount(gpu.levels);
    gpu.feedback = std::make_unique<GpuFeedback>(int(std::max<size_t>(ids, 1)), ids, 1);
    gpu.lod.bias = lodBias;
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
