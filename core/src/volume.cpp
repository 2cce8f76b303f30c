#include <brickray/core/volume.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <brickray/core/error.h>

namespace brickray {

size_t voxelTypeSize(VoxelType type) {
    switch (type) {
        case VoxelType::U8:
            return 1;
        case VoxelType::U16:
            return 2;
        case VoxelType::I16:
            return 2;
        case VoxelType::F32:
            return 4;
    }
    return 0;
}

std::string_view voxelTypeName(VoxelType type) {
    switch (type) {
        case VoxelType::U8:
            return "u8";
        case VoxelType::U16:
            return "u16";
        case VoxelType::I16:
            return "i16";
        case VoxelType::F32:
            return "f32";
    }
    return "?";
}

VoxelType parseVoxelType(std::string_view name) {
    for (VoxelType t : {VoxelType::U8, VoxelType::U16, VoxelType::I16, VoxelType::F32})
        if (voxelTypeName(t) == name) return t;
    throw InputError("unknown voxel type '" + std::string(name) +
                     "' (expected u8, u16, i16 or f32)");
}

DenseVolume::DenseVolume(glm::ivec3 dims, VoxelType type) {
    if (dims.x < 1 || dims.y < 1 || dims.z < 1)
        throw InputError("volume dimensions must be at least 1 in every axis");
    desc_.dims = dims;
    desc_.type = type;
    values_.assign(desc_.voxelCount(), 0.0f);
}

float DenseVolume::clampedAt(glm::ivec3 p) const {
    p = glm::clamp(p, glm::ivec3(0), desc_.dims - 1);
    return at(p.x, p.y, p.z);
}

void DenseVolume::updateValueRange() {
    float lo = std::numeric_limits<float>::infinity();
    float hi = -lo;
    for (float v : values_) {
        if (std::isnan(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    if (lo > hi) lo = hi = 0.0f;  // all NaN (or empty)
    desc_.valueMin = lo;
    desc_.valueMax = hi;
}

}  // namespace brickray
