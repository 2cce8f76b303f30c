#include "brk_stream.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <tbb/parallel_for.h>

#include <brickray/bricking/bricker.h>
#include <brickray/core/error.h>

namespace brickray::brk {
namespace {

/// The same rounding as encodeVoxels (bricker.cpp): NaN -> 0, round half away, clamp.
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
            // + 0: round(-0.3) is -0, which the integer type stores as +0.
            values[i] = std::isnan(v) ? 0.0f : float(std::clamp(std::round(v), lo, hi)) + 0.0f;
        }
    });
}

}  // namespace

glm::ivec3 halveDims(glm::ivec3 dims) {
    return (dims + 1) / 2;
}

void quantize(VoxelType type, float* values, size_t count) {
    switch (type) {
        case VoxelType::U8:
            return quantizeAs<uint8_t>(values, count);
        case VoxelType::U16:
            return quantizeAs<uint16_t>(values, count);
        case VoxelType::I16:
            return quantizeAs<int16_t>(values, count);
        case VoxelType::F32:
            return;
    }
}

int rowPlanesBegin(const BrickLayout& layout, int brickRow) {
    return std::max(0, brickRow * layout.brickSize - layout.apron);
}

int rowPlanesEnd(const BrickLayout& layout, int brickRow) {
    return std::min(layout.volumeDims.z, (brickRow + 1) * layout.brickSize + layout.apron);
}

PlaneWindow::PlaneWindow(glm::ivec3 dims, int capacityPlanes, bool withMask)
    : dims_(dims), planeVoxels_(size_t(dims.x) * size_t(dims.y)), capacity_(capacityPlanes) {
    values_.resize(size_t(capacity_) * planeVoxels_);
    if (withMask) mask_.resize(values_.size());
}

bool gatherBrick(const PlaneWindow& window, const BrickLayout& layout, glm::ivec3 b, float* out) {
    const int edge = layout.storedEdge();
    const glm::ivec3 start = layout.brickOrigin(b) - layout.apron, dims = window.dims();
    // Clamped x offsets once per brick: the inner loop is then a gather without branches.
    int xs[1024];
    BR_CHECK_LE(edge, 1024);
    for (int x = 0; x < edge; ++x) xs[x] = std::clamp(start.x + x, 0, dims.x - 1);
    bool active = !window.hasMask();
    for (int z = 0; z < edge; ++z) {
        int gz = std::clamp(start.z + z, 0, dims.z - 1);
        BR_CHECK(gz >= window.zBegin() && gz < window.zEnd());
        const float* plane = window.plane(gz);
        const uint8_t* mask = window.hasMask() ? window.maskPlane(gz) : nullptr;
        for (int y = 0; y < edge; ++y) {
            size_t row = size_t(std::clamp(start.y + y, 0, dims.y - 1)) * size_t(dims.x);
            for (int x = 0; x < edge; ++x) *out++ = plane[row + size_t(xs[x])];
            if (mask && !active)
                for (int x = 0; x < edge; ++x) active = active || mask[row + size_t(xs[x])];
        }
    }
    return active;
}

bool allSameBits(const float* values, size_t count) {
    uint32_t first;
    std::memcpy(&first, values, sizeof(first));
    for (size_t i = 1; i < count; ++i) {
        uint32_t bits;
        std::memcpy(&bits, values + i, sizeof(bits));
        if (bits != first) return false;
    }
    return true;
}

Downsampler::Downsampler(glm::ivec3 fineDims, LodFilter filter, VoxelType type, bool withMask)
    : fineDims_(fineDims), coarseDims_(halveDims(fineDims)), filter_(filter), type_(type) {
    size_t n = size_t(coarseDims_.x) * size_t(coarseDims_.y);
    if (filter_ == LodFilter::Mean) sum_.assign(n, 0.0);
    if (filter_ == LodFilter::Max) max_.assign(n, 0.0f);
    count_.assign(n, 0);
    out_.assign(n, 0.0f);
    if (withMask) active_.assign(n, 0), outMask_.assign(n, 0);
}

void Downsampler::accumulateRow(int cy, const float* plane, const uint8_t* mask) {
    size_t base = size_t(cy) * size_t(coarseDims_.x);
    int yEnd = std::min(2 * cy + 2, fineDims_.y);
    for (int cx = 0; cx < coarseDims_.x; ++cx) {
        size_t c = base + size_t(cx);
        int xEnd = std::min(2 * cx + 2, fineDims_.x);
        for (int y = 2 * cy; y < yEnd; ++y)
            for (int x = 2 * cx; x < xEnd; ++x) {
                size_t f = size_t(y) * size_t(fineDims_.x) + size_t(x);
                if (mask) active_[c] |= mask[f];
                float v = plane[f];
                if (std::isnan(v)) continue;
                if (filter_ == LodFilter::Mean)
                    sum_[c] += double(v);
                else
                    max_[c] = count_[c] == 0 ? v : std::max(max_[c], v);
                ++count_[c];
            }
    }
}

void Downsampler::emitRow(int cy) {
    size_t base = size_t(cy) * size_t(coarseDims_.x);
    for (size_t c = base; c < base + size_t(coarseDims_.x); ++c) {
        float v = std::numeric_limits<float>::quiet_NaN();
        if (count_[c] > 0) v = filter_ == LodFilter::Mean ? float(sum_[c] / count_[c]) : max_[c];
        out_[c] = v;
        count_[c] = 0;
        if (filter_ == LodFilter::Mean) sum_[c] = 0.0;
        if (!active_.empty()) outMask_[c] = active_[c], active_[c] = 0;
    }
    quantize(type_, out_.data() + base, size_t(coarseDims_.x));
}

bool Downsampler::push(int z, const float* plane, const uint8_t* mask) {
    bool complete = (z % 2 == 1) || z == fineDims_.z - 1;
    // Rows of coarse voxels are independent: split them over the cores.
    tbb::parallel_for(tbb::blocked_range<int>(0, coarseDims_.y, 8), [&](const auto& range) {
        for (int cy = range.begin(); cy < range.end(); ++cy) {
            accumulateRow(cy, plane, mask);
            if (complete) emitRow(cy);
        }
    });
    return complete;
}

}  // namespace brickray::brk
