// The C++ type behind each VoxelType, and the one rounding rule of integer storage, for the
// bricking code that works in the storage type: one switch and one formula instead of one per
// function.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <brickray/core/volume.h>

namespace brickray::brk {

/// Calls f(T{}) with T the storage type of `type` (uint8_t, uint16_t, int16_t or float) and
/// returns what f returns.
template <typename F>
decltype(auto) withStorageType(VoxelType type, F&& f) {
    switch (type) {
        case VoxelType::U8:
            return f(uint8_t{});
        case VoxelType::U16:
            return f(uint16_t{});
        case VoxelType::I16:
            return f(int16_t{});
        case VoxelType::F32:
            break;
    }
    return f(float{});
}

/// What the integer type T stores for `value` (data units): rounded half away from zero,
/// clamped to T's range; NaN is stored as 0.
template <typename T>
T storedInteger(double value) {
    constexpr double lo = double(std::numeric_limits<T>::min());
    constexpr double hi = double(std::numeric_limits<T>::max());
    return std::isnan(value) ? T(0) : T(std::clamp(std::round(value), lo, hi));
}

}  // namespace brickray::brk
