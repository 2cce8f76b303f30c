#include <brickray/bricking/bricker.h>

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "storage_type.h"

namespace brickray {
namespace {

template <typename T>
void encodeAs(const float* values, size_t count, uint8_t* out) {
    if constexpr (std::is_floating_point_v<T>) {
        std::memcpy(out, values, count * sizeof(float));
    } else {
        for (size_t i = 0; i < count; ++i) {
            T t = brk::storedInteger<T>(double(values[i]));
            std::memcpy(out + i * sizeof(T), &t, sizeof(T));
        }
    }
}

template <typename T>
float decodeAs(const uint8_t* payload, size_t index) {
    T t;
    std::memcpy(&t, payload + index * sizeof(T), sizeof(T));
    return float(t);
}

bool sameBits(float a, float b) {
    return std::memcmp(&a, &b, sizeof(float)) == 0;
}

/// Gathers the stored voxels of brick b (interior + apron, clamped at the border).
std::vector<float> gatherBrick(const DenseVolume& volume, const BrickLayout& layout, glm::ivec3 b) {
    int edge = layout.storedEdge();
    glm::ivec3 start = layout.storedOrigin(b);
    std::vector<float> values(layout.storedVoxels());
    size_t i = 0;
    for (int z = 0; z < edge; ++z)
        for (int y = 0; y < edge; ++y)
            for (int x = 0; x < edge; ++x)
                values[i++] = volume.clampedAt(start + glm::ivec3(x, y, z));
    return values;
}

}  // namespace

void encodeVoxels(VoxelType type, const float* values, size_t count, uint8_t* out) {
    brk::withStorageType(type, [&](auto t) { encodeAs<decltype(t)>(values, count, out); });
}

float decodeVoxel(VoxelType type, const uint8_t* payload, size_t index) {
    return brk::withStorageType(type,
                                [&](auto t) { return decodeAs<decltype(t)>(payload, index); });
}

void decodeVoxels(VoxelType type, const uint8_t* payload, size_t count, float* out) {
    brk::withStorageType(type, [&](auto t) {
        for (size_t i = 0; i < count; ++i) out[i] = decodeAs<decltype(t)>(payload, i);
    });
}

BrickedVolume brickVolume(const DenseVolume& volume, int brickSize, int apron) {
    BrickedVolume out;
    out.desc = volume.desc();
    out.layout = BrickLayout(volume.dims(), brickSize, apron);
    out.bricks.resize(out.layout.brickCount());
    size_t typeSize = voxelTypeSize(volume.desc().type);
    for (size_t i = 0; i < out.bricks.size(); ++i) {
        std::vector<float> values = gatherBrick(volume, out.layout, out.layout.brickCoord(i));
        Brick& brick = out.bricks[i];
        bool constant = std::all_of(values.begin(), values.end(),
                                    [&](float v) { return sameBits(v, values[0]); });
        if (constant) {
            brick.kind = BrickKind::Constant;
            brick.constant = values[0];
            continue;
        }
        brick.kind = BrickKind::Data;
        brick.payload.resize(values.size() * typeSize);
        encodeVoxels(volume.desc().type, values.data(), values.size(), brick.payload.data());
    }
    return out;
}

}  // namespace brickray
