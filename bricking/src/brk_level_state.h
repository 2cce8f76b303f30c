// The state the slab-wise bricker (brk_writer.cpp) keeps per level of detail: the level's
// window of z-planes (or of xy tiles on the tiled path), its downsampler towards the next
// level, where its tables lie in the index, and two sets of slots for the brick row being cut
// and the one being written.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/bricking/brick_layout.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_format.h>
#include <brickray/bricking/brk_writer.h>

#include "brk_output.h"
#include "brk_slabs.h"
#include "brk_tiles.h"
#include "large_buffer.h"

namespace brickray::brk {

/// One brick of the row being processed: its record and stored bytes until the row is written.
struct BrickSlot {
    BrickRecord record{};
    /// Payload as stored in its first record.storedSize bytes, then zeros up to a multiple of
    /// the direct-I/O alignment. Page-aligned and never shrunk, so allocated once, not per row.
    /// With codec none the brick is gathered here directly, as voxels of the storage type.
    LargeBuffer<uint8_t> stored{OutputFile::kDirectAlignment};
};

/// The bricking state of one level of detail. T: the storage type (float for f32).
template <typename T>
struct LevelState {
    /// `readAhead`: room for the next row's B planes too (level 0 reads them while the
    /// current row is processed). `tiled`: planes of xy tiles instead (tiles), no read-ahead.
    /// `banded`: no window and no slots here; each band pass makes its own (brk_writer.cpp).
    LevelState(glm::ivec3 dims, const BrickingOptions& o, bool sparse, bool readAhead, bool tiled,
               bool banded)
        : layout(dims, o.brickSize, o.apron),
          window(dims,
                 tiled || banded ? 0 : layout.storedEdge() + (readAhead ? layout.brickSize : 0),
                 sparse && !tiled && !banded),
          tiles(tiled ? std::make_unique<TiledWindow>(dims, tileEdge(o.brickSize),
                                                      layout.storedEdge())
                      : nullptr),
          rows{std::vector<BrickSlot>(banded ? 0 : rowBricks()),
               std::vector<BrickSlot>(banded ? 0 : rowBricks())} {}
    size_t rowBricks() const { return size_t(layout.gridDims().x) * size_t(layout.gridDims().y); }
    BrickLayout layout;
    PlaneWindow<T> window;
    std::unique_ptr<TiledWindow> tiles;         // the tiled path's window
    std::optional<Downsampler<T>> downsampler;  // towards the next level, if any
    std::optional<TiledDownsampler> tiledDownsampler;
    LevelEntry entry{};
    int nextRow = 0;
    /// Brick rows alternate between two sets of slots: one is cut while the previous one is
    /// still being written (SlabBricker::writeRow in brk_writer.cpp).
    std::vector<BrickSlot> rows[2];
    BrkLevelInfo info;
    /// The regions of the Data bricks cut so far, in the order they were cut (the level's part
    /// of the region section, written after the payloads).
    std::vector<glm::vec2> dataRegions;
    /// Banded passes cut bricks out of index order: the region blocks of dataRegions in index
    /// order (empty where they are in it already).
    std::vector<uint32_t> regionOrder;
};

}  // namespace brickray::brk
