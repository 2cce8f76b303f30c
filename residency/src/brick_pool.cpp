#include <brickray/residency/brick_pool.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <br_shared.h>
#include <brickray/core/error.h>

namespace brickray {

using namespace shared;

gl::Format atlasFormat(VoxelType type) {
    switch (type) {
        case VoxelType::U8:
            return gl::Format::R8;
        case VoxelType::U16:
            return gl::Format::R16;
        case VoxelType::I16:
            return gl::Format::R16Snorm;
        case VoxelType::F32:
            return gl::Format::R32F;
    }
    return gl::Format::R8;
}

double normalisedScale(VoxelType type) {
    switch (type) {
        case VoxelType::U8:
            return 255.0;
        case VoxelType::U16:
            return 65535.0;
        case VoxelType::I16:
            return 32767.0;
        case VoxelType::F32:
            return 1.0;
    }
    return 1.0;
}

namespace {
/// Slots per axis that fit a 3D texture and the page entry's slot coordinates.
int maxSlotsPerAxis(int slotEdge, int max3DTextureSize = gl::max3DTextureSize()) {
    return std::min(max3DTextureSize / slotEdge, int(BR_SLOT_COORD_MASK) + 1);
}
}  // namespace

BrickPool::BrickPool(int slotCount, int slotEdge, VoxelType type, bool linearFilter)
    : slotEdge_(slotEdge), type_(type), linearFilter_(linearFilter) {
    BR_CHECK_GT(slotEdge, 0);
    slotCount = std::max(slotCount, 1);
    int maxPerAxis = maxSlotsPerAxis(slotEdge);
    if (maxPerAxis < 1)
        throw GlError("brick slots of " + std::to_string(slotEdge) +
                      " texels exceed the 3D texture limit");
    // A near-cubic arrangement keeps every axis well inside the limit.
    int sx = std::min(maxPerAxis, int(std::ceil(std::cbrt(double(slotCount)))));
    int sy = std::min(maxPerAxis, int(std::ceil(std::sqrt(double(slotCount) / sx))));
    int sz = (slotCount + sx * sy - 1) / (sx * sy);
    if (sz > maxPerAxis)
        throw GlError("a brick pool of " + std::to_string(slotCount) +
                      " slots exceeds the 3D texture limit");
    slotsPerAxis_ = {sx, sy, sz};
    capacity_ = sx * sy * sz;
    layers_ = sz;
    atlas_ = gl::Texture(slotsPerAxis_ * slotEdge, atlasFormat(type), linearFilter);
}

glm::ivec3 BrickPool::arrangeAtMost(size_t maxSlots, int slotEdge, int max3DTextureSize) {
    int limit = maxSlotsPerAxis(slotEdge, max3DTextureSize);
    if (maxSlots < 1 || limit < 1) return glm::ivec3(0);
    // The most slots that fit, and among those the most cubic arrangement (limit <= 1024 per
    // axis, so this is at most 10^6 cheap steps, usually a few thousand).
    glm::ivec3 best(0);
    size_t bestCount = 0;
    int bestSpread = 0;
    for (int x = 1; x <= limit; ++x)
        for (int y = 1; y <= x; ++y) {
            size_t z = std::min(size_t(limit), maxSlots / (size_t(x) * size_t(y)));
            if (z < 1) break;
            size_t count = size_t(x) * size_t(y) * z;
            int spread = std::max(x, int(z)) - std::min(y, int(z));
            if (count > bestCount || (count == bestCount && spread < bestSpread)) {
                best = {x, y, int(z)};
                bestCount = count;
                bestSpread = spread;
            }
        }
    return best;
}

BrickPool::BrickPool(glm::ivec3 slotsPerAxis, int slotEdge, VoxelType type, bool linearFilter,
                     int layers)
    : slotEdge_(slotEdge), slotsPerAxis_(slotsPerAxis), type_(type), linearFilter_(linearFilter) {
    BR_CHECK(slotEdge > 0 && slotsPerAxis.x > 0 && slotsPerAxis.y > 0 && slotsPerAxis.z > 0);
    if (glm::any(glm::greaterThan(slotsPerAxis, glm::ivec3(maxSlotsPerAxis(slotEdge)))))
        throw GlError("a brick pool of " + std::to_string(slotsPerAxis.x) + "x" +
                      std::to_string(slotsPerAxis.y) + "x" + std::to_string(slotsPerAxis.z) +
                      " slots exceeds the 3D texture limit");
    capacity_ = slotsPerAxis.x * slotsPerAxis.y * slotsPerAxis.z;
    layers_ = layers > 0 ? std::min(layers, slotsPerAxis.z) : slotsPerAxis.z;
    atlas_ = gl::Texture(glm::ivec3(slotsPerAxis.x, slotsPerAxis.y, layers_) * slotEdge,
                         atlasFormat(type), linearFilter);
}

uint64_t BrickPool::reserve(int slot, uint64_t spareBytes) {
    BR_CHECK(slot >= 0 && slot < capacity_);
    int need = slotCoord(slot).z + 1;
    if (need <= layers_) return 0;
    int layers = std::min(slotsPerAxis_.z, std::max(need, 2 * layers_));
    glm::ivec3 size = glm::ivec3(slotsPerAxis_.x, slotsPerAxis_.y, layers) * slotEdge_;
    uint64_t oldBytes = atlas_.bytes();
    uint64_t newBytes =
        uint64_t(size.x) * uint64_t(size.y) * uint64_t(size.z) * gl::formatSize(atlasFormat(type_));
    if (newBytes <= spareBytes) {
        gl::Texture grown(size, atlasFormat(type_), linearFilter_);  // throws: nothing changed
        gl::copyTexture(atlas_, grown, glm::ivec3(0));
        atlas_ = std::move(grown);
        layers_ = layers;
        return oldBytes + newBytes;
    }
    // Through the host: the GPU holds one atlas at a time.
    std::vector<uint8_t> held(oldBytes);
    atlas_.download(held.data(), held.size());
    glm::ivec3 oldSize = atlas_.size();
    atlas_ = gl::Texture();
    try {
        atlas_ = gl::Texture(size, atlasFormat(type_), linearFilter_);
    } catch (const GlError&) {
        atlas_ = gl::Texture(oldSize, atlasFormat(type_), linearFilter_);
        atlas_.upload(glm::ivec3(0), oldSize, held.data());
        throw;
    }
    atlas_.upload(glm::ivec3(0), oldSize, held.data());
    layers_ = layers;
    return newBytes;
}

void BrickPool::capAtAllocated() {
    slotsPerAxis_.z = layers_;
    capacity_ = allocatedSlots();
}

size_t BrickPool::slotBytes(int slotEdge, VoxelType type) {
    return size_t(slotEdge) * size_t(slotEdge) * size_t(slotEdge) *
           gl::formatSize(atlasFormat(type));
}

glm::ivec3 BrickPool::slotCoord(int slot) const {
    BR_CHECK(slot >= 0 && slot < capacity_);
    int sx = slotsPerAxis_.x, sy = slotsPerAxis_.y;
    return {slot % sx, (slot / sx) % sy, slot / (sx * sy)};
}

void BrickPool::upload(int slot, const uint8_t* payload) {
    atlas_.upload(slotCoord(slot) * slotEdge_, glm::ivec3(slotEdge_), payload);
}

}  // namespace brickray
