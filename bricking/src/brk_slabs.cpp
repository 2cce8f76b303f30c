#include "brk_slabs.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <tbb/parallel_for.h>

#include <brickray/bricking/bricker.h>
#include <brickray/core/error.h>

#include "storage_type.h"

namespace brickray::brk {
namespace {

/// The rounding of encodeVoxels (storedInteger), values staying float.
template <typename T>
void quantizeAs(float* values, size_t count) {
    constexpr double lo = double(std::numeric_limits<T>::min());
    constexpr double hi = double(std::numeric_limits<T>::max());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 1 << 16), [&](const auto& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
            double v = values[i];
            // Readers of integer files give representable values: test that first, cheaply.
            // (Rewriting it also turns -0 into +0, which the storage type cannot tell apart.)
            if (v >= lo && v <= hi && v == double(int64_t(v))) {
                values[i] = float(int64_t(v));
                continue;
            }
            values[i] = float(storedInteger<T>(v));  // -0 comes back as +0, as stored
        }
    });
}

}  // namespace

glm::ivec3 halveDims(glm::ivec3 dims) {
    return (dims + 1) / 2;
}

void quantize(VoxelType type, float* values, size_t count) {
    withStorageType(type, [&](auto t) {
        if constexpr (std::is_integral_v<decltype(t)>) quantizeAs<decltype(t)>(values, count);
    });
}

int rowPlanesBegin(const BrickLayout& layout, int brickRow) {
    return std::max(0, brickRow * layout.brickSize - layout.apron);
}

int rowPlanesEnd(const BrickLayout& layout, int brickRow) {
    return std::min(layout.volumeDims.z, (brickRow + 1) * layout.brickSize + layout.apron);
}

RegionGrid rowRegionGrid(const BrickLayout& layout, int brickRow, int regionSize) {
    glm::ivec3 dims = layout.volumeDims;
    return RegionGrid({dims.x, dims.y, layout.interiorSize({0, 0, brickRow}).z}, regionSize);
}

glm::ivec3 rowBrick(const BrickLayout& layout, size_t i) {
    const size_t gx = size_t(layout.gridDims().x);
    return {int(i % gx), int(i / gx), 0};
}

void appendBrickRegions(const RegionGrid& rowGrid, glm::ivec3 brickInRow, int brickSize,
                        std::vector<glm::vec2>& out) {
    const int perBrick = brickSize / rowGrid.regionSize;
    const glm::ivec3 first = brickInRow * perBrick;
    const float inf = std::numeric_limits<float>::infinity();
    for (int z = 0; z < perBrick; ++z)
        for (int y = 0; y < perBrick; ++y)
            for (int x = 0; x < perBrick; ++x) {
                glm::ivec3 r = first + glm::ivec3(x, y, z);
                bool inside = glm::all(glm::lessThan(r, rowGrid.dims));
                out.push_back(inside ? rowGrid.minMax[rowGrid.index(r)] : glm::vec2(inf, -inf));
            }
}

glm::vec2 constantRegion(float constant) {
    const float inf = std::numeric_limits<float>::infinity();
    return std::isnan(constant) ? glm::vec2(inf, -inf) : glm::vec2(constant);
}

template <typename T>
bool gatherBrick(const PlaneWindow<T>& window, const BrickLayout& layout, glm::ivec3 b, T* out) {
    const int edge = layout.storedEdge();
    const glm::ivec3 start = layout.storedOrigin(b), dims = window.dims();
    // Stored x in [x0, x1) lies inside the volume and is one block copy; the clamped voxels
    // before and after it repeat the border voxels.
    const int x0 = std::clamp(-start.x, 0, edge), x1 = std::clamp(dims.x - start.x, x0, edge);
    const size_t inside = size_t(x1 - x0);
    // A band holds rows [rowBegin, rowEnd) of each plane: the block's rows, clamped, must be in it.
    const int rowBegin = window.rowBegin();
    BR_CHECK(std::clamp(start.y, 0, dims.y - 1) >= rowBegin &&
             std::clamp(start.y + edge - 1, 0, dims.y - 1) < window.rowEnd());
    bool active = !window.hasMask();
    for (int z = 0; z < edge; ++z) {
        int gz = std::clamp(start.z + z, 0, dims.z - 1);
        BR_CHECK(gz >= window.zBegin() && gz < window.zEnd());
        const T* plane = window.plane(gz);
        const uint8_t* mask = window.hasMask() ? window.maskPlane(gz) : nullptr;
        for (int y = 0; y < edge; ++y, out += edge) {
            const size_t row =
                size_t(std::clamp(start.y + y, 0, dims.y - 1) - rowBegin) * size_t(dims.x);
            const T* from = plane + row;
            std::fill(out, out + x0, from[0]);
            // A loop, not memcpy: rows are a few dozen bytes, shorter than a call's overhead.
            const T* __restrict in = from + (start.x + x0);
            T* __restrict to = out + x0;
            for (size_t x = 0; x < inside; ++x) to[x] = in[x];
            std::fill(out + x1, out + edge, from[dims.x - 1]);
            if (mask && !active)
                for (int x = 0; x < edge; ++x)
                    active = active || mask[row + size_t(std::clamp(start.x + x, 0, dims.x - 1))];
        }
    }
    return active;
}

template <typename T>
bool allSameBits(const T* values, size_t count) {
    // Compared as unsigned bit patterns (NaN and -0 by bits), in blocks without early exit
    // so that the compiler vectorises the block.
    using Bits = std::conditional_t<sizeof(T) == 4, uint32_t,
                                    std::conditional_t<sizeof(T) == 2, uint16_t, uint8_t>>;
    static_assert(sizeof(Bits) == sizeof(T));
    auto bitsAt = [&](size_t i) {
        Bits bits;
        std::memcpy(&bits, values + i, sizeof(bits));
        return bits;
    };
    const Bits first = bitsAt(0);
    for (size_t i = 0; i < count;) {
        size_t end = std::min(count, i + 256);
        Bits differ = 0;
        for (; i < end; ++i) differ |= Bits(bitsAt(i) ^ first);
        if (differ != 0) return false;
    }
    return true;
}

template <typename T>
Downsampler<T>::Downsampler(glm::ivec3 fineDims, LodFilter filter, VoxelType type, bool withMask)
    : fineDims_(fineDims), coarseDims_(halveDims(fineDims)), filter_(filter), type_(type) {
    size_t n = size_t(coarseDims_.x) * size_t(coarseDims_.y);
    if constexpr (kFloat) {
        if (filter_ == LodFilter::Mean) sum_.assign(n, 0.0);
        if (filter_ == LodFilter::Max) max_.assign(n, 0.0f);
        count_.assign(n, 0);
    } else {
        acc_.assign(n, filter_ == LodFilter::Max ? std::numeric_limits<int32_t>::min() : 0);
    }
    out_.assign(n, T(0));
    if (withMask) active_.assign(n, 0), outMask_.assign(n, 0);
}

template <typename T>
void Downsampler<T>::accumulateRow(int cy, const T* plane, const uint8_t* mask) {
    const size_t base = size_t(cy) * size_t(coarseDims_.x), fx = size_t(fineDims_.x);
    const int yEnd = std::min(2 * cy + 2, fineDims_.y);
    if (mask)
        for (int y = 2 * cy; y < yEnd; ++y)
            for (size_t x = 0; x < fx; ++x) active_[base + x / 2] |= mask[size_t(y) * fx + x];
    if constexpr (kFloat) {
        for (int cx = 0; cx < coarseDims_.x; ++cx) {
            size_t c = base + size_t(cx);
            int xEnd = std::min(2 * cx + 2, fineDims_.x);
            for (int y = 2 * cy; y < yEnd; ++y)
                for (int x = 2 * cx; x < xEnd; ++x) {
                    float v = plane[size_t(y) * fx + size_t(x)];
                    if (std::isnan(v)) continue;
                    if (filter_ == LodFilter::Mean)
                        sum_[c] += double(v);
                    else
                        max_[c] = count_[c] == 0 ? v : std::max(max_[c], v);
                    ++count_[c];
                }
        }
    } else {
        // Integers: sums of at most 8 values are exact in int32, so order does not matter.
        int32_t* acc = acc_.data() + base;
        const size_t pairs = fx / 2;
        for (int y = 2 * cy; y < yEnd; ++y) {
            const T* p = plane + size_t(y) * fx;
            if (filter_ == LodFilter::Mean) {
                for (size_t cx = 0; cx < pairs; ++cx)
                    acc[cx] += int32_t(p[2 * cx]) + int32_t(p[2 * cx + 1]);
                if (fx % 2 == 1) acc[pairs] += int32_t(p[fx - 1]);
            } else {
                for (size_t cx = 0; cx < pairs; ++cx)
                    acc[cx] = std::max(acc[cx], int32_t(std::max(p[2 * cx], p[2 * cx + 1])));
                if (fx % 2 == 1) acc[pairs] = std::max(acc[pairs], int32_t(p[fx - 1]));
            }
        }
    }
}

/// The integer mean as the float path computes it: float(double sum / count), then rounded
/// half away from zero (quantize()); the sum and the quotient are exact in double.
template <typename T>
T integerMean(int32_t sum, int count) {
    return storedInteger<T>(double(float(double(sum) / double(count))));
}

template <typename T>
void Downsampler<T>::emitRow(int cy, int planes) {
    const size_t base = size_t(cy) * size_t(coarseDims_.x);
    if (!active_.empty())
        for (size_t c = base; c < base + size_t(coarseDims_.x); ++c)
            outMask_[c] = active_[c], active_[c] = 0;
    if constexpr (kFloat) {
        for (size_t c = base; c < base + size_t(coarseDims_.x); ++c) {
            float v = std::numeric_limits<float>::quiet_NaN();
            if (count_[c] > 0)
                v = filter_ == LodFilter::Mean ? float(sum_[c] / count_[c]) : max_[c];
            out_[c] = v;
            count_[c] = 0;
            if (filter_ == LodFilter::Mean) sum_[c] = 0.0;
        }
        quantize(type_, out_.data() + base, size_t(coarseDims_.x));
    } else {
        const int ny = 2 * cy + 1 < fineDims_.y ? 2 : 1;
        for (int cx = 0; cx < coarseDims_.x; ++cx) {
            size_t c = base + size_t(cx);
            if (filter_ == LodFilter::Max) {
                out_[c] = T(acc_[c]);
                acc_[c] = std::numeric_limits<int32_t>::min();
            } else {
                int nx = 2 * cx + 1 < fineDims_.x ? 2 : 1;
                out_[c] = integerMean<T>(acc_[c], nx * ny * planes);
                acc_[c] = 0;
            }
        }
    }
}

template <typename T>
bool Downsampler<T>::push(int z, const T* plane, const uint8_t* mask) {
    bool complete = (z % 2 == 1) || z == fineDims_.z - 1;
    int planes = z % 2 == 1 ? 2 : 1;
    // Rows of coarse voxels are independent: split them over the cores.
    tbb::parallel_for(tbb::blocked_range<int>(0, coarseDims_.y, 8), [&](const auto& range) {
        for (int cy = range.begin(); cy < range.end(); ++cy) {
            accumulateRow(cy, plane, mask);
            if (complete) emitRow(cy, planes);
        }
    });
    return complete;
}

#define BR_INSTANTIATE_SLABS(T)                                                              \
    template bool gatherBrick<T>(const PlaneWindow<T>&, const BrickLayout&, glm::ivec3, T*); \
    template bool allSameBits<T>(const T*, size_t);                                          \
    template class Downsampler<T>;
BR_INSTANTIATE_SLABS(uint8_t)
BR_INSTANTIATE_SLABS(uint16_t)
BR_INSTANTIATE_SLABS(int16_t)
BR_INSTANTIATE_SLABS(float)
#undef BR_INSTANTIATE_SLABS

}  // namespace brickray::brk
