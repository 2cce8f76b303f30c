#include "brk_tiles.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <tbb/parallel_for.h>

#include <brickray/core/error.h>

namespace brickray::brk {
namespace {

bool sameBits(float a, float b) {
    return std::memcmp(&a, &b, sizeof(float)) == 0;
}

const float* blockValues(const uint8_t* block) {
    return reinterpret_cast<const float*>(block);
}

}  // namespace

uint8_t* TileBlockPool::take() {
    std::lock_guard lock(mutex_);
    peak_ = std::max(peak_, ++inUse_);
    if (free_.empty()) {
        all_.push_back(std::make_unique<uint8_t[]>(blockBytes_));
        return all_.back().get();
    }
    uint8_t* block = free_.back();
    free_.pop_back();
    return block;
}

void TileBlockPool::give(uint8_t* block) {
    std::lock_guard lock(mutex_);
    --inUse_;
    free_.push_back(block);
}

TiledWindow::TiledWindow(glm::ivec3 dims, int edge, int capacityPlanes)
    : dims_(dims),
      edge_(edge),
      tiles_((glm::ivec2(dims) + edge - 1) / edge),
      capacity_(capacityPlanes),
      pool_(std::make_unique<TileBlockPool>(edge)),
      planes_(size_t(capacityPlanes), std::vector<Tile>(size_t(tiles_.x) * size_t(tiles_.y))) {}

TiledWindow::~TiledWindow() {
    for (std::vector<Tile>& plane : planes_) release(plane);
}

void TiledWindow::release(std::vector<Tile>& plane) {
    for (Tile& t : plane)
        if (t.block) pool_->give(t.block), t.block = nullptr;
}

void TiledWindow::dropBelow(int z) {
    int to = std::max(zBegin_, std::min(z, zEnd_));
    for (; zBegin_ < to; ++zBegin_) release(planes_[slot(zBegin_)]);
}

void TiledWindow::setUniform(int z, int tx, int ty, float value, bool active) {
    BR_CHECK(z >= zEnd_ && hasRoomUpTo(z));
    Tile& t = planes_[slot(z)][index(tx, ty)];
    if (t.block) pool_->give(t.block);
    t = Tile{value, uint8_t(active), nullptr};
}

void TiledWindow::setBlock(int z, int tx, int ty, uint8_t* block) {
    BR_CHECK(z >= zEnd_ && hasRoomUpTo(z));
    Tile& t = planes_[slot(z)][index(tx, ty)];
    if (t.block) pool_->give(t.block);
    // Uniform after all (within the volume): no block.
    const size_t n = size_t(edge_) * size_t(edge_);
    const float* v = blockValues(block);
    const uint8_t* a = block + n * sizeof(float);
    const int nx = std::min(edge_, dims_.x - tx * edge_),
              ny = std::min(edge_, dims_.y - ty * edge_);
    bool uniform = true;
    for (int y = 0; y < ny && uniform; ++y)
        for (int x = 0; x < nx; ++x) {
            size_t i = size_t(y) * size_t(edge_) + size_t(x);
            if (!sameBits(v[i], v[0]) || a[i] != a[0]) {
                uniform = false;
                break;
            }
        }
    if (uniform) {
        t = Tile{v[0], a[0], nullptr};
        pool_->give(block);
        return;
    }
    t = Tile{0.0f, 0, block};
}

void TiledWindow::setVoxels(int z, int tx, int ty, const float* values, const uint8_t* active,
                            size_t stride) {
    uint8_t* block = pool_->take();
    const size_t e = size_t(edge_), n = e * e;
    for (size_t y = 0; y < e; ++y) {
        std::memcpy(block + y * e * sizeof(float), values + y * stride, e * sizeof(float));
        std::memcpy(block + n * sizeof(float) + y * e, active + y * stride, e);
    }
    setBlock(z, tx, ty, block);
}

float TiledWindow::value(int x, int y, int z) const {
    const Tile& t = tile(z, x / edge_, y / edge_);
    if (!t.block) return t.value;
    return blockValues(t.block)[size_t(y % edge_) * size_t(edge_) + size_t(x % edge_)];
}

bool TiledWindow::active(int x, int y, int z) const {
    const Tile& t = tile(z, x / edge_, y / edge_);
    if (!t.block) return t.active != 0;
    const size_t n = size_t(edge_) * size_t(edge_);
    return t.block[n * sizeof(float) + size_t(y % edge_) * size_t(edge_) + size_t(x % edge_)] != 0;
}

void WindowTileSink::uniform(int tx, int ty, float value, bool active) {
    for (int z = 0; z < count_; ++z) window_.setUniform(z0_ + z, tx, ty, value, active);
}

void WindowTileSink::dense(int tx, int ty, const float* values, const uint8_t* active) {
    const size_t e = size_t(window_.edge()), plane = e * e;
    for (int z = 0; z < count_; ++z)
        window_.setVoxels(z0_ + z, tx, ty, values + size_t(z) * plane, active + size_t(z) * plane,
                          e);
}

void readTilesThroughSlab(VolumeSource& source, int z0, int count, TiledWindow& window) {
    const glm::ivec3 dims = window.dims();
    const int e = window.edge();
    const size_t plane = size_t(dims.x) * size_t(dims.y);
    std::vector<float> values(plane);
    std::vector<uint8_t> active(plane);
    // Tiles read past the border: padded copies of the plane, one tile wide more on x and y.
    const size_t px = size_t(window.tiles().x) * size_t(e), py = size_t(window.tiles().y) * e;
    std::vector<float> paddedValues(px * py);
    std::vector<uint8_t> paddedActive(px * py);
    for (int z = z0; z < z0 + count; ++z) {
        source.readSlab(z, 1, values.data(), active.data());
        for (size_t y = 0; y < size_t(dims.y); ++y) {
            std::memcpy(&paddedValues[y * px], &values[y * size_t(dims.x)], dims.x * sizeof(float));
            std::memcpy(&paddedActive[y * px], &active[y * size_t(dims.x)], size_t(dims.x));
        }
        for (int ty = 0; ty < window.tiles().y; ++ty)
            for (int tx = 0; tx < window.tiles().x; ++tx) {
                size_t at = size_t(ty) * size_t(e) * px + size_t(tx) * size_t(e);
                window.setVoxels(z, tx, ty, &paddedValues[at], &paddedActive[at], px);
            }
    }
}

bool uniformBrick(const TiledWindow& window, const BrickLayout& layout, glm::ivec3 b, float& value,
                  bool& active) {
    const glm::ivec3 dims = window.dims(), start = layout.storedOrigin(b);
    const glm::ivec3 lo = glm::clamp(start, glm::ivec3(0), dims - 1);
    const glm::ivec3 hi = glm::clamp(start + layout.storedEdge() - 1, glm::ivec3(0), dims - 1);
    const int e = window.edge();
    const Tile& first = window.tile(lo.z, lo.x / e, lo.y / e);
    if (first.block) return false;
    for (int z = lo.z; z <= hi.z; ++z)
        for (int ty = lo.y / e; ty <= hi.y / e; ++ty)
            for (int tx = lo.x / e; tx <= hi.x / e; ++tx) {
                const Tile& t = window.tile(z, tx, ty);
                if (t.block || !sameBits(t.value, first.value) || t.active != first.active)
                    return false;
            }
    value = first.value, active = first.active != 0;
    return true;
}

bool gatherTiledBrick(const TiledWindow& window, const BrickLayout& layout, glm::ivec3 b,
                      float* out) {
    const int edge = layout.storedEdge(), e = window.edge();
    const glm::ivec3 start = layout.storedOrigin(b), dims = window.dims();
    // Per stored x: its tile column and the offset in the tile (clamped to the volume).
    std::vector<int> tileX(static_cast<size_t>(edge)), localX(static_cast<size_t>(edge));
    for (int x = 0; x < edge; ++x) {
        int gx = std::clamp(start.x + x, 0, dims.x - 1);
        tileX[size_t(x)] = gx / e, localX[size_t(x)] = gx % e;
    }
    const size_t n = size_t(e) * size_t(e);
    bool active = false;
    for (int z = 0; z < edge; ++z) {
        int gz = std::clamp(start.z + z, 0, dims.z - 1);
        BR_CHECK(gz >= window.zBegin() && gz < window.zEnd());
        for (int y = 0; y < edge; ++y, out += edge) {
            int gy = std::clamp(start.y + y, 0, dims.y - 1), ty = gy / e;
            size_t row = size_t(gy % e) * size_t(e);
            for (int x = 0; x < edge; ++x) {
                const Tile& t = window.tile(gz, tileX[size_t(x)], ty);
                if (!t.block) {
                    out[x] = t.value, active = active || t.active;
                    continue;
                }
                size_t i = row + size_t(localX[size_t(x)]);
                out[x] = blockValues(t.block)[i];
                active = active || t.block[n * sizeof(float) + i];
            }
        }
    }
    return active;
}

float filterUniform(float v, int n, LodFilter filter) {
    // Downsampler<float>'s arithmetic on n copies of v.
    double sum = 0.0;
    float max = 0.0f;
    int count = 0;
    for (int i = 0; i < n; ++i) {
        if (std::isnan(v)) continue;
        sum += double(v);
        max = count == 0 ? v : std::max(max, v);
        ++count;
    }
    if (count == 0) return std::numeric_limits<float>::quiet_NaN();
    return filter == LodFilter::Mean ? float(sum / count) : max;
}

float TiledDownsampler::filterVoxel(const TiledWindow& fine, int z0, int planes, int cx, int cy,
                                    bool& active) const {
    // Downsampler<float>: planes in z order, then y, then x; NaN ignored.
    const int xEnd = std::min(2 * cx + 2, fineDims_.x), yEnd = std::min(2 * cy + 2, fineDims_.y);
    double sum = 0.0;
    float max = 0.0f;
    int count = 0;
    for (int z = z0; z < z0 + planes; ++z)
        for (int y = 2 * cy; y < yEnd; ++y)
            for (int x = 2 * cx; x < xEnd; ++x) {
                active = active || fine.active(x, y, z);
                float v = fine.value(x, y, z);
                if (std::isnan(v)) continue;
                if (filter_ == LodFilter::Mean)
                    sum += double(v);
                else
                    max = count == 0 ? v : std::max(max, v);
                ++count;
            }
    if (count == 0) return std::numeric_limits<float>::quiet_NaN();
    return filter_ == LodFilter::Mean ? float(sum / count) : max;
}

void TiledDownsampler::coarseTile(const TiledWindow& fine, int z0, int planes, TiledWindow& coarse,
                                  int cz, int tx, int ty) const {
    // All contributing fine tiles uniform with one value and flag: so is the coarse tile, if
    // every block size the dense filter may see gives the same bits.
    const glm::ivec2 fineTiles = fine.tiles();
    const Tile& first = fine.tile(z0, 2 * tx, 2 * ty);
    bool uniform = !first.block;
    for (int z = z0; z < z0 + planes && uniform; ++z)
        for (int y = 2 * ty; y < std::min(2 * ty + 2, fineTiles.y) && uniform; ++y)
            for (int x = 2 * tx; x < std::min(2 * tx + 2, fineTiles.x) && uniform; ++x) {
                const Tile& t = fine.tile(z, x, y);
                uniform = !t.block && sameBits(t.value, first.value) && t.active == first.active;
            }
    if (uniform) {
        float v = filterUniform(first.value, 1, filter_);
        for (int n : {2, 4, 8})
            uniform = uniform && sameBits(v, filterUniform(first.value, n, filter_));
        if (uniform) return coarse.setUniform(cz, tx, ty, v, first.active != 0);
    }
    const int e = coarse.edge();
    const size_t n = size_t(e) * size_t(e);
    uint8_t* block = coarse.pool().take();
    std::memset(block, 0, n * (sizeof(float) + 1));
    auto* values = reinterpret_cast<float*>(block);
    const glm::ivec3 dims = coarse.dims();
    for (int y = 0; y < std::min(e, dims.y - ty * e); ++y)
        for (int x = 0; x < std::min(e, dims.x - tx * e); ++x) {
            bool active = false;
            size_t i = size_t(y) * size_t(e) + size_t(x);
            values[i] = filterVoxel(fine, z0, planes, tx * e + x, ty * e + y, active);
            block[n * sizeof(float) + i] = uint8_t(active);
        }
    coarse.setBlock(cz, tx, ty, block);
}

bool TiledDownsampler::push(const TiledWindow& fine, int z, TiledWindow& coarse) const {
    bool complete = (z % 2 == 1) || z == fineDims_.z - 1;
    if (!complete) return false;
    const int planes = z % 2 == 1 ? 2 : 1, z0 = z - planes + 1, cz = coarse.zEnd();
    BR_CHECK(z0 >= fine.zBegin() && z < fine.zEnd());
    BR_CHECK(coarse.hasRoomUpTo(cz));
    const glm::ivec2 tiles = coarse.tiles();
    tbb::parallel_for(0, tiles.y, [&](int ty) {
        for (int tx = 0; tx < tiles.x; ++tx) coarseTile(fine, z0, planes, coarse, cz, tx, ty);
    });
    return true;
}

}  // namespace brickray::brk
