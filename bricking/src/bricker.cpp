#include <brickray/bricking/bricker.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace brickray {
namespace {

template <typename T>
void encodeInteger(const float* values, size_t count, uint8_t* out) {
    constexpr double lo = double(std::numeric_limits<T>::min());
    constexpr double hi = double(std::numeric_limits<T>::max());
    for (size_t i = 0; i < count; ++i) {
        double v = std::isnan(values[i]) ? 0.0 : std::clamp(std::round(double(values[i])), lo, hi);
        T t = T(v);
        std::memcpy(out + i * sizeof(T), &t, sizeof(T));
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
    glm::ivec3 start = layout.brickOrigin(b) - layout.apron;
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
    switch (type) {
        case VoxelType::U8:
            encodeInteger<uint8_t>(values, count, out);
            break;
        case VoxelType::U16:
            encodeInteger<uint16_t>(values, count, out);
            break;
        case VoxelType::I16:
            encodeInteger<int16_t>(values, count, out);
            break;
        case VoxelType::F32:
            std::memcpy(out, values, count * sizeof(float));
            break;
    }
}

float decodeVoxel(VoxelType type, const uint8_t* payload, size_t index) {
    switch (type) {
        case VoxelType::U8:
            return decodeAs<uint8_t>(payload, index);
        case VoxelType::U16:
            return decodeAs<uint16_t>(payload, index);
        case VoxelType::I16:
            return decodeAs<int16_t>(payload, index);
        case VoxelType::F32:
            return decodeAs<float>(payload, index);
    }
    return 0.0f;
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
