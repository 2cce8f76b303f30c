// The tiled counterparts of brk_slabs.h, for sparse sources: a level's window of z-planes in
// which each plane is a grid of xy tiles (aligned to the level's brick grid: tileEdge()), each
// either uniform (one value, one active flag, no voxels) or dense (B*B voxels and flags from a
// shared pool). Memory then follows the tiles that hold more than one value, not X*Y. Bricks
// whose stored block touches only uniform tiles of one value are classified without
// gathering voxels; the others are gathered from the tiles and go through the same
// classification as the slab path. The downsampler gives every coarse voxel the bits the
// dense Downsampler gives it (same arithmetic in the same order), and a coarse tile whose
// fine tiles are all uniform with one value and flag is uniform without per-voxel work.
// Only for f32, the storage type of every sparse source.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/bricking/brick_layout.h>
#include <brickray/bricking/brk_format.h>
#include <brickray/bricking/volume_source.h>

namespace brickray::brk {

/// The tile edge for bricks of edge B: 16 or 8 where they divide B (closer to a narrow band
/// than B, at 16 bytes per tile and plane), else B. Tiles stay aligned to the brick grid.
inline int tileEdge(int brickSize) {
    return brickSize % 16 == 0 ? 16 : brickSize % 8 == 0 ? 8 : brickSize;
}

/// Dense tile storage, recycled: a block holds edge^2 floats then edge^2 flags.
class TileBlockPool {
  public:
    explicit TileBlockPool(int edge) : blockBytes_(size_t(edge) * size_t(edge) * 5) {}
    uint8_t* take();
    void give(uint8_t* block);
    /// Blocks in use now and at most so far (for tests and reports).
    size_t inUse() const { return inUse_; }
    size_t peakInUse() const { return peak_; }

  private:
    size_t blockBytes_;
    std::mutex mutex_;
    std::vector<std::unique_ptr<uint8_t[]>> all_;
    std::vector<uint8_t*> free_;
    size_t inUse_ = 0, peak_ = 0;
};

/// One tile of one plane: uniform (block == nullptr) or dense.
struct Tile {
    float value = 0.0f;
    uint8_t active = 0;
    uint8_t* block = nullptr;  // edge^2 floats then edge^2 flags
};

/// The planes [zBegin(), zEnd()) of a level as tiles, in a ring of `capacityPlanes` planes.
class TiledWindow {
  public:
    TiledWindow(glm::ivec3 dims, int edge, int capacityPlanes);
    ~TiledWindow();
    TiledWindow(const TiledWindow&) = delete;
    TiledWindow& operator=(const TiledWindow&) = delete;

    glm::ivec3 dims() const { return dims_; }
    int edge() const { return edge_; }
    glm::ivec2 tiles() const { return tiles_; }
    int zBegin() const { return zBegin_; }
    int zEnd() const { return zEnd_; }
    bool hasRoomUpTo(int zLast) const { return zLast - zBegin_ < capacity_; }
    void commit(int count) { zEnd_ += count; }
    /// Forgets planes below z; their dense blocks go back to the pool.
    void dropBelow(int z);

    const Tile& tile(int z, int tx, int ty) const { return planes_[slot(z)][index(tx, ty)]; }
    /// Plane z >= zEnd() (room for it in the ring): sets a tile, uniform or from edge^2 voxels
    /// and flags at `values` / `active` with rows `stride` apart (kept dense unless all of
    /// its voxels inside the volume have the same bits and flag).
    void setUniform(int z, int tx, int ty, float value, bool active);
    void setVoxels(int z, int tx, int ty, const float* values, const uint8_t* active,
                   size_t stride);
    /// Sets the tile from a block taken from pool() and filled (kept unless uniform).
    void setBlock(int z, int tx, int ty, uint8_t* block);
    TileBlockPool& pool() { return *pool_; }

    float value(int x, int y, int z) const;
    bool active(int x, int y, int z) const;

  private:
    size_t slot(int z) const { return size_t(z % capacity_); }
    size_t index(int tx, int ty) const { return size_t(ty) * size_t(tiles_.x) + size_t(tx); }
    void release(std::vector<Tile>& plane);

    glm::ivec3 dims_;
    int edge_;
    glm::ivec2 tiles_;
    int capacity_;
    int zBegin_ = 0, zEnd_ = 0;
    std::unique_ptr<TileBlockPool> pool_;
    std::vector<std::vector<Tile>> planes_;
};

/// A TileSink that writes planes [z0, z0 + count) of a window.
class WindowTileSink final : public TileSink {
  public:
    WindowTileSink(TiledWindow& window, int z0, int count)
        : window_(window), z0_(z0), count_(count) {}
    void uniform(int tx, int ty, float value, bool active) override;
    void dense(int tx, int ty, const float* values, const uint8_t* active) override;

  private:
    TiledWindow& window_;
    int z0_, count_;
};

/// Slab [z0, z0 + count) of any source into the window through readSlab() (for sparse sources
/// without readTiles(): memory of one slab).
void readTilesThroughSlab(VolumeSource& source, int z0, int count, TiledWindow& window);

/// True when every tile the stored block of brick b touches (clamped to the volume) is uniform
/// with the bits and flag of the first; `value` and `active` are then theirs.
bool uniformBrick(const TiledWindow& window, const BrickLayout& layout, glm::ivec3 b, float& value,
                  bool& active);

/// gatherBrick() from tiles: the stored block of b, x fastest; returns whether any stored
/// voxel is active.
bool gatherTiledBrick(const TiledWindow& window, const BrickLayout& layout, glm::ivec3 b,
                      float* out);

/// Level k tiles in, level k+1 tiles out: the voxels Downsampler<float> gives, bit for bit.
class TiledDownsampler {
  public:
    TiledDownsampler(glm::ivec3 fineDims, LodFilter filter)
        : fineDims_(fineDims), filter_(filter) {}
    /// Fine plane z (in increasing order) is in `fine`; when it completes coarse plane z / 2,
    /// writes that plane as plane coarse.zEnd() of `coarse` (not committed) and returns true.
    bool push(const TiledWindow& fine, int z, TiledWindow& coarse) const;

  private:
    void coarseTile(const TiledWindow& fine, int z0, int planes, TiledWindow& coarse, int cz,
                    int tx, int ty) const;
    float filterVoxel(const TiledWindow& fine, int z0, int planes, int cx, int cy,
                      bool& active) const;

    glm::ivec3 fineDims_;
    LodFilter filter_;
};

/// The coarse value the dense Downsampler gives a block of n (1, 2, 4 or 8) copies of v.
float filterUniform(float v, int n, LodFilter filter);

}  // namespace brickray::brk
