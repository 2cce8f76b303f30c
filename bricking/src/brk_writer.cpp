/// @file brk_writer.cpp
/// The slab-wise bricker: a cascade of per-level states, each a window of B + 2A z-planes.
/// Level 0 reads the source slab by slab, exactly the planes its next brick row needs; every
/// plane a level receives also goes through that level's 2x2x2 downsampler, whose completed
/// planes feed the next level. A level cuts a brick row as soon as its window holds the row's
/// last apron plane, then drops the planes no later row needs. Bricks of a row are processed
/// in parallel into per-brick slots; offsets are assigned and bytes written in brick order
/// afterwards, so the output is the same whatever the thread timing.
///
/// Sparse f32 sources (OpenVDB) go through the same cascade with windows of xy tiles instead
/// of dense planes (brk_tiles.h): the same bytes, memory and time that follow the occupied
/// tiles. BrickingOptions::slabPath keeps the dense windows for them, as the reference.
///
/// File order: header (patched last), index (its size is known from the dims before any
/// voxel is read, so rows of brick records are written in place as rows complete and nothing
/// grows with Z in memory), payloads, the region section (the regions of Data bricks only,
/// kept in memory until the payloads are out: (B/R)^3 * 8 bytes per Data brick, 1/256 of its
/// f32 voxels at R = 8) and the metadata JSON at the end (the value range and histogram are
/// known only then). The metadata, the level directory and the header are written by
/// brk_trailer.cpp.
#include <brickray/bricking/brk_writer.h>

#include <algorithm>
#include <cstring>
#include <optional>

#include <future>
#include <utility>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/error.h>
#include <brickray/core/version.h>

#include "brk_bands.h"
#include "brk_level_state.h"
#include "brk_output.h"
#include "brk_slabs.h"
#include "brk_tiles.h"
#include "brk_trailer.h"
#include "checksum.h"
#include "codec.h"
#include "large_buffer.h"
#include "storage_type.h"

namespace brickray {
namespace {

using brk::BrickRecord;
using brk::BrickSlot;
using brk::LevelEntry;
using brk::LevelState;

uint64_t alignUp(uint64_t value, uint64_t alignment) {
    return (value + alignment - 1) / alignment * alignment;
}

void validate(const BrickingOptions& o) {
    if (o.brickSize < 1 || o.brickSize > brk::kMaxBrickSize)
        throw InputError("brick size must be between 1 and " + std::to_string(brk::kMaxBrickSize));
    if (o.apron < 1 || o.apron > o.brickSize)
        throw InputError(
            "apron must be between 1 (region min/max needs a one-voxel border) and the brick size");
    if (o.regionSize < 1 || (o.regionSize & (o.regionSize - 1)) != 0 ||
        o.brickSize % o.regionSize != 0)
        throw InputError("region size must be a power of two that divides the brick size");
    if (o.payloadAlignment < 1 || (o.payloadAlignment & (o.payloadAlignment - 1)) != 0)
        throw InputError("payload alignment must be a power of two");
    if (o.codec == brk::Codec::Zstd && (o.codecLevel < 1 || o.codecLevel > 19))
        throw InputError("zstd level must be between 1 and 19");
    if (o.maxLevels < 0) throw InputError("maximum level count must not be negative");
}

/// Voxels stay in their storage type T from the source to the file: nothing is converted to
/// float and back (integer min/max, sums and comparisons are exact, so this gives the bytes
/// the float formulation of FORMAT.md gives, which bricker.cpp and verify still use).
template <typename T>
class SlabBricker {
  public:
    SlabBricker(VolumeSource& source, const BrickingOptions& options, brk::OutputFile& out)
        : source_(source),
          options_(options),
          out_(out),
          desc_(source.desc()),
          sparse_(source.sparse()),
          tiled_(std::is_same_v<T, float> && sparse_ && !options.slabPath),
          levelSet_(options.levelSet || source.levelSet()),
          lodFilter_(
              options.lodFilter.value_or(levelSet_ ? brk::LodFilter::Mean : brk::LodFilter::Max)),
          stats_(desc_.type) {
        std::memset(zeros_.data(), 0, kZeroBytes);
        chooseBands();
        planLevels();
    }

    BrickingResult run() {
        readSource();
        finishPayloadWrite();
        for (const LevelState<T>& level : levels_)
            BR_CHECK_EQ(level.nextRow, level.layout.gridDims().z);
        writeRegionSection();
        uint64_t fileBytes = writeTrailer();
        return {int(levels_.size()), fileBytes, sourceBytes(), bandPasses_};
    }

  private:
    uint64_t planeBytes() const {
        return uint64_t(desc_.dims.x) * uint64_t(desc_.dims.y) * voxelTypeSize(desc_.type);
    }
    uint64_t sourceBytes() const { return planeBytes() * uint64_t(desc_.dims.z); }

    /// Levels, their downsamplers and where their tables go in the index.
    void planLevels() {
        int count = brkLevelCount(desc_.dims, options_.brickSize, options_.maxLevels);
        glm::ivec3 dims = desc_.dims;
        for (int k = 0; k < count; ++k, dims = brk::halveDims(dims)) {
            levels_.emplace_back(dims, options_, sparse_, k == 0, tiled_, !bands_.empty());
            if (k + 1 < count && tiled_) levels_.back().tiledDownsampler.emplace(dims, lodFilter_);
            if (k + 1 < count && !tiled_)
                levels_.back().downsampler.emplace(dims, lodFilter_, desc_.type, sparse_);
        }
        uint64_t offset = indexOffset_ + levels_.size() * sizeof(LevelEntry);
        for (LevelState<T>& level : levels_) {
            LevelEntry& e = level.entry;
            // The dims alone: a grid over the level's box is 8 B per region (2 GB at 8192 wide).
            glm::ivec3 regions = RegionGrid::dimsFor(level.layout.volumeDims, options_.regionSize);
            for (int a = 0; a < 3; ++a)
                e.dims[a] = uint32_t(level.layout.volumeDims[a]),
                e.regionDims[a] = uint32_t(regions[a]);
            e.brickCount = level.layout.brickCount();
            e.brickTableOffset = offset;
            offset += e.brickCount * sizeof(BrickRecord);
            level.info.dims = level.layout.volumeDims;
        }
        indexSize_ = offset - indexOffset_;
        payloadOffset_ = nextPayload_ = alignUp(offset, options_.payloadAlignment);
    }

    /// Reads planes [z0, z0 + count) of level 0 into its ring (in pieces where it wraps), in
    /// the storage type: straight from the source where it can (one read per piece), else as
    /// floats through a staging buffer of a few MiB, encoded (rounded and clamped) once, so
    /// that classification, regions and the next level all see the values the file stores.
    /// Runs on the read-ahead thread while the cascade drops planes (zBegin) on this one, so it
    /// touches only the planes it fills: the caller checks the room before it starts.
    void readPlanes(int z0, int count) {
        brk::PlaneWindow<T>& window = levels_[0].window;
        const size_t plane = window.planeVoxels();
        for (int z = z0; z < z0 + count;) {
            int n = std::min(z0 + count - z, window.contiguousFrom(z));
            if (!sparse_ && source_.readStoredSlab(z, n, window.values(z))) {
                z += n;
                continue;
            }
            n = std::min(n, std::max(1, int(kStagingBytes / (plane * sizeof(float)))));
            staging_.resize(size_t(n) * plane);
            source_.readSlab(z, n, staging_.data(), window.mask(z));
            encodeVoxels(desc_.type, staging_.data(), staging_.size(),
                         reinterpret_cast<uint8_t*>(window.values(z)));
            z += n;
        }
    }

    /// Level 0: one slab per brick row, exactly the planes that row still needs. The next slab
    /// is read on another thread while the current one goes through the cascade: reading
    /// (I/O, conversion) and cutting then overlap, and the ring keeps both apart.
    void readSource() {
        if (tiled_) return readTiledSource();
        if (!bands_.empty()) return readBandedSource();
        const BrickLayout& layout = levels_[0].layout;
        int rows = layout.gridDims().z, z0 = 0, count = brk::rowPlanesEnd(layout, 0);
        BR_CHECK(levels_[0].window.hasRoomUpTo(count - 1));
        readPlanes(z0, count);
        for (int row = 0; row < rows; ++row) {
            levels_[0].window.commit(count);
            int nextZ0 = z0 + count;
            int nextCount = row + 1 < rows ? brk::rowPlanesEnd(layout, row + 1) - nextZ0 : 0;
            // A thread of its own, not a TBB worker: while it waits for the disk, both cores
            // stay with the bricks.
            std::future<void> readAhead;
            // The next slab must fit beside every plane the current row still uses; checked
            // here, before the read-ahead starts (ThreadSanitizer found the check racing
            // dropBelow() when the reading thread made it).
            BR_CHECK(nextCount == 0 || levels_[0].window.hasRoomUpTo(nextZ0 + nextCount - 1));
            if (nextCount > 0)
                readAhead = std::async(std::launch::async, [this, nextZ0, nextCount] {
                    readPlanes(nextZ0, nextCount);
                });
            try {
                planesArrived(0, z0, count);
            } catch (...) {
                if (readAhead.valid()) readAhead.wait();
                throw;
            }
            if (readAhead.valid()) readAhead.get();
            if (options_.progress)
                options_.progress(uint64_t(nextZ0) * planeBytes(), sourceBytes());
            z0 = nextZ0, count = nextCount;
        }
    }

    /// The tiled path: one slab of tiles per brick row, read and then cut (no read-ahead: the
    /// reader runs on all cores, and a second slab would be memory that follows the width).
    void readTiledSource() {
        brk::TiledWindow& window = *levels_[0].tiles;
        const BrickLayout& layout = levels_[0].layout;
        for (int row = 0, z0 = 0; row < layout.gridDims().z; ++row) {
            int count = brk::rowPlanesEnd(layout, row) - z0;
            BR_CHECK(window.hasRoomUpTo(z0 + count - 1));
            brk::WindowTileSink sink(window, z0, count);
            // count is 0 for a last row whose planes the previous read already brought.
            if (count > 0 && !source_.readTiles(z0, count, window.edge(), sink))
                brk::readTilesThroughSlab(source_, z0, count, window);
            window.commit(count);
            tiledPlanesArrived(0, z0, count);
            z0 += count;
            if (options_.progress) options_.progress(uint64_t(z0) * planeBytes(), sourceBytes());
        }
    }

    // ---- banded passes: dense volumes whose planes are too wide for one pass in memory ----

    /// Bytes of one brick slot's payload buffer and of one thread's gathering scratch.
    uint64_t slotBytes(const BrickLayout& layout) const {
        return alignUp(brk::encodeBound(options_.codec, layout.storedVoxels() * sizeof(T)),
                       kDirect);
    }
    /// The downsampler's buffers per coarse voxel (Downsampler's constructor).
    uint64_t downsamplerBytesPerVoxel() const {
        if constexpr (std::is_floating_point_v<T>)
            return (lodFilter_ == brk::LodFilter::Mean ? 8 : 4) + 1 + sizeof(T);
        else
            return 4 + sizeof(T);
    }
    /// What one pass of whole planes holds over every level at once (the buffers of
    /// LevelState, the downsamplers, one row's regions, the staging and the scratch).
    uint64_t onePassBytes(const std::vector<BrickLayout>& layouts) const {
        uint64_t total = kStagingBytes + kZeroBytes;
        for (size_t k = 0; k < layouts.size(); ++k) {
            const BrickLayout& l = layouts[k];
            const uint64_t plane = uint64_t(l.volumeDims.x) * uint64_t(l.volumeDims.y);
            const int planes = l.storedEdge() + (k == 0 ? l.brickSize : 0);
            total += plane * uint64_t(planes) * sizeof(T);
            total += 2 * uint64_t(l.gridDims().x) * uint64_t(l.gridDims().y) * slotBytes(l);
            if (k + 1 < layouts.size()) total += (plane + 3) / 4 * downsamplerBytesPerVoxel();
        }
        return total + scratchBytes(layouts[0]) + rowGridBytes(layouts[0], layouts[0].gridDims().y);
    }
    /// What a band pass of `bands` brick rows of level `layout` holds.
    uint64_t bandPassBytes(const BrickLayout& l, int bands, bool last, bool wholePlanes) const {
        const glm::ivec3 d = l.volumeDims;
        const uint64_t rows = uint64_t(std::min(d.y, bands * l.brickSize + 2 * l.apron));
        uint64_t total = kZeroBytes + rows * uint64_t(d.x) * uint64_t(l.storedEdge()) * sizeof(T);
        total += 2 * uint64_t(l.gridDims().x) * uint64_t(bands) * slotBytes(l);
        if (!last) total += (rows * uint64_t(d.x) + 3) / 4 * downsamplerBytesPerVoxel();
        // A source that cannot read rows: a whole plane and its floats (readSourceRows()).
        if (wholePlanes) total += uint64_t(d.x) * uint64_t(d.y) * (sizeof(T) + sizeof(float));
        return total + scratchBytes(l) + rowGridBytes(l, bands);
    }
    uint64_t regionsBound(const std::vector<BrickLayout>& layouts) const {
        uint64_t total = 0;
        for (const BrickLayout& l : layouts)
            total += l.brickCount() *
                     brk::regionsPerBrick(options_.brickSize, options_.regionSize) *
                     brk::kRegionBytes;
        return total;
    }
    uint64_t scratchBytes(const BrickLayout& l) const {
        const uint64_t threads = uint64_t(std::max(1, tbb::this_task_arena::max_concurrency()));
        return threads * l.storedVoxels() * sizeof(T);
    }
    uint64_t rowGridBytes(const BrickLayout& l, int bands) const {
        const uint64_t R = uint64_t(options_.regionSize), perBrick = uint64_t(l.brickSize) / R;
        return uint64_t(l.gridDims().x) * perBrick * uint64_t(bands) * perBrick * perBrick *
               brk::kRegionBytes;
    }

    /// One pass of whole planes where it fits the memory limit (or the source is sparse:
    /// its memory follows what is occupied); otherwise, per level, the tallest band of brick
    /// rows that fits, an even count so that bands halve onto the next level's rows. Throws
    /// InputError where even two rows do not fit.
    void chooseBands() {
        if (sparse_) return;
        std::vector<BrickLayout> layouts;
        glm::ivec3 dims = desc_.dims;
        const int count = brkLevelCount(dims, options_.brickSize, options_.maxLevels);
        for (int k = 0; k < count; ++k, dims = brk::halveDims(dims))
            layouts.emplace_back(dims, options_.brickSize, options_.apron);
        const bool wholePlanes = !source_.readStoredRows(0, 0, 0, 0, nullptr);
        if (options_.bandBricks > 0) {
            for (const BrickLayout& l : layouts)
                bands_.push_back(std::min(l.gridDims().y, (options_.bandBricks + 1) / 2 * 2));
            return;
        }
        const uint64_t limit =
            options_.memoryLimit > 0 ? options_.memoryLimit : brk::physicalMemoryBytes() / 4;
        // The regions of every Data brick stay in memory until the end (writeRegionSection):
        // at most every brick's, 1/8 more for the coarse levels.
        const uint64_t resident = brk::residentBytes(), regions = regionsBound(layouts);
        const uint64_t held = resident + regions;
        // An eighth of the room and 12 MiB are left for what the formulas do not see: the
        // allocator's slack and alignment, huge-page rounding, thread stacks, the codec's
        // contexts (measured: about 9 MiB at 2 MiB planes on 2 threads).
        const uint64_t margin = (limit > held ? (limit - held) / 8 : 0) + kMarginBytes;
        const uint64_t room = limit > held + margin ? limit - held - margin : 0;
        if (onePassBytes(layouts) <= room) return;
        for (size_t k = 0; k < layouts.size(); ++k) {
            const BrickLayout& l = layouts[k];
            const bool last = k + 1 == layouts.size(), whole = k == 0 && wholePlanes;
            int bands = l.gridDims().y;
            while (bands > 2 && bandPassBytes(l, bands, last, whole) > room)
                bands = std::max(2, (bands - 1) / 2 * 2);
            const uint64_t need = bandPassBytes(l, bands, last, whole);
            if (need > room) {
                constexpr uint64_t MiB = uint64_t(1) << 20;
                throw InputError("bricking " + std::to_string(desc_.dims.x) + "x" +
                                 std::to_string(desc_.dims.y) + "x" + std::to_string(desc_.dims.z) +
                                 " voxels under a memory limit of " + std::to_string(limit / MiB) +
                                 " MiB: the process holds " + std::to_string(resident / MiB) +
                                 " MiB, the bricks' regions take up to " +
                                 std::to_string(regions / MiB) + " MiB, and the narrowest band (" +
                                 std::to_string(bands) + " brick rows of level " +
                                 std::to_string(k) + ", " + std::to_string(l.volumeDims.x) +
                                 " voxels wide) needs " + std::to_string((need + MiB - 1) / MiB) +
                                 " MiB more; raise --memory to at least " +
                                 std::to_string((held + (need + kMarginBytes) * 8 / 7) / MiB + 1) +
                                 " MiB");
            }
            bands_.push_back(bands);
        }
    }

    /// Level by level, band by band: level k's pass writes level k+1's voxels into a
    /// temporary file, which is the next pass's source.
    void readBandedSource() {
        std::unique_ptr<brk::LevelFile> input;
        uint64_t done = 0, total = 0;
        for (const LevelState<T>& level : levels_)
            total += uint64_t(level.layout.volumeDims.x) * uint64_t(level.layout.volumeDims.y) *
                     uint64_t(level.layout.volumeDims.z) * sizeof(T);
        for (size_t k = 0; k < levels_.size(); ++k) {
            std::unique_ptr<brk::LevelFile> next;
            if (k + 1 < levels_.size())
                next = std::make_unique<brk::LevelFile>(
                    out_.path(), levels_[k + 1].layout.volumeDims, sizeof(T));
            const int rows = levels_[k].layout.gridDims().y;
            for (int by0 = 0; by0 < rows; by0 += bands_[k]) {
                bandPass(k, input.get(), next.get(), by0, std::min(rows, by0 + bands_[k]), done,
                         total);
                ++bandPasses_;
            }
            levels_[k].nextRow = levels_[k].layout.gridDims().z;
            finishBandedLevel(levels_[k]);
            input = std::move(next);
        }
    }

    /// Brick rows [by0, by1) of level k through all of z, from `input` (null: the source):
    /// a window of B + 2A planes of those rows and their apron rows, cut row by row; the
    /// band's interior rows go through the downsampler into `next`.
    void bandPass(size_t k, const brk::LevelFile* input, brk::LevelFile* next, int by0, int by1,
                  uint64_t& done, uint64_t total) {
        LevelState<T>& level = levels_[k];
        const BrickLayout& layout = level.layout;
        const glm::ivec3 dims = layout.volumeDims;
        const int y0 = by0 * layout.brickSize, y1 = std::min(dims.y, by1 * layout.brickSize);
        const int rowBegin = std::max(0, y0 - layout.apron);
        const int rowEnd = std::min(dims.y, y1 + layout.apron);
        finishPayloadWrite();  // the slots are resized below
        for (std::vector<BrickSlot>& row : level.rows)
            row.resize(size_t(layout.gridDims().x) * size_t(by1 - by0));
        brk::PlaneWindow<T> window(dims, layout.storedEdge(), false, rowBegin, rowEnd);
        std::optional<brk::Downsampler<T>> down;
        if (next) down.emplace(glm::ivec3(dims.x, y1 - y0, dims.z), lodFilter_, desc_.type, false);
        const size_t interior = size_t(y0 - rowBegin) * size_t(dims.x);
        const int rows = layout.gridDims().z;
        for (int bz = 0, z0 = 0; bz < rows; ++bz) {
            const int zEnd = brk::rowPlanesEnd(layout, bz);
            BR_CHECK(window.hasRoomUpTo(zEnd - 1));
            for (int z = z0; z < zEnd;) {
                const int n = std::min(zEnd - z, window.contiguousFrom(z));
                if (input)
                    input->readRows(z, n, rowBegin, rowEnd, window.values(z));
                else
                    readSourceRows(z, n, rowBegin, rowEnd, window.values(z));
                z += n;
            }
            window.commit(zEnd - z0);
            for (int z = z0; z < zEnd && down; ++z)
                if (down->push(z, window.plane(z) + interior, nullptr))
                    next->writeRows(z / 2, y0 / 2, down->coarseDims().y, down->coarse());
            cutBand(k, level, window, bz, by0, y1);
            if (bz + 1 < rows) window.dropBelow(brk::rowPlanesBegin(layout, bz + 1));
            done += uint64_t(y1 - y0) * uint64_t(dims.x) *
                    uint64_t(layout.interiorSize({0, 0, bz}).z) * sizeof(T);
            if (options_.progress) options_.progress(done, total);
            z0 = zEnd;
        }
    }

    /// Rows [y0, y1) of source planes [z, z + n) in the storage type: read as rows where the
    /// source can, else plane by plane (through floats where it must) and cut.
    void readSourceRows(int z, int n, int y0, int y1, T* out) {
        if (source_.readStoredRows(z, n, y0, y1, out)) return;
        const size_t x = size_t(desc_.dims.x), plane = x * size_t(desc_.dims.y);
        const size_t band = x * size_t(y1 - y0);
        wholePlanes_.reserve(plane);
        for (int i = 0; i < n; ++i) {
            if (!source_.readStoredSlab(z + i, 1, wholePlanes_.data())) {
                staging_.resize(plane);
                source_.readSlab(z + i, 1, staging_.data(), nullptr);
                encodeVoxels(desc_.type, staging_.data(), plane,
                             reinterpret_cast<uint8_t*>(wholePlanes_.data()));
            }
            std::memcpy(out + size_t(i) * band, wholePlanes_.data() + size_t(y0) * x,
                        band * sizeof(T));
        }
    }

    /// The band's bricks of brick row bz (interior rows [by0 * B, y1)), as cutRow() cuts a
    /// whole row.
    void cutBand(size_t k, LevelState<T>& level, const brk::PlaneWindow<T>& window, int bz, int by0,
                 int y1) {
        const BrickLayout& layout = level.layout;
        const int y0 = by0 * layout.brickSize;
        const size_t firstBrick = layout.brickIndex({0, by0, bz});
        RegionGrid rowGrid({layout.volumeDims.x, y1 - y0, layout.interiorSize({0, 0, bz}).z},
                           options_.regionSize);
        std::vector<BrickSlot>& row = level.rows[bz % 2];
        tbb::parallel_for(size_t(0), row.size(), [&](size_t i) {
            processBrick(k, level, window, layout.brickCoord(firstBrick + i), by0, row[i], rowGrid);
        });
        writeRow(level, bz, firstBrick, rowGrid);
    }

    /// The level's Data bricks were numbered as they were cut: renumber them in index order
    /// in the index (read back and rewritten a chunk at a time), and keep the order in which
    /// their regions go out.
    void finishBandedLevel(LevelState<T>& level) {
        finishPayloadWrite();
        for (std::vector<BrickSlot>& row : level.rows) row = std::vector<BrickSlot>();
        const uint64_t count = level.entry.brickCount;
        constexpr uint64_t kChunk = 1 << 16;
        std::vector<BrickRecord> records;
        level.regionOrder.reserve(level.info.dataBricks);
        for (uint64_t first = 0; first < count; first += kChunk) {
            records.resize(size_t(std::min(kChunk, count - first)));
            const uint64_t at = level.entry.brickTableOffset + first * sizeof(BrickRecord);
            const size_t bytes = records.size() * sizeof(BrickRecord);
            out_.readAt(at, records.data(), bytes);
            for (BrickRecord& r : records) {
                if (r.kind != uint8_t(BrickKind::Data)) continue;
                level.regionOrder.push_back(r.regionBlock);  // its block as cut
                r.regionBlock = uint32_t(level.regionOrder.size() - 1);
            }
            out_.writeAt(at, records.data(), bytes);
        }
    }

    void tiledPlanesArrived(size_t k, int z0, int count) {
        LevelState<T>& level = levels_[k];
        for (int z = z0; z < z0 + count && level.tiledDownsampler; ++z) {
            brk::TiledWindow& next = *levels_[k + 1].tiles;
            if (!level.tiledDownsampler->push(*level.tiles, z, next)) continue;
            next.commit(1);
            tiledPlanesArrived(k + 1, next.zEnd() - 1, 1);
        }
        brk::forEachCompleteRow(level.layout, *level.tiles, level.nextRow,
                                [&] { cutRow(k, level); });
    }

    /// Planes [z0, z0 + count) of level k are in its window: downsample them into level k+1
    /// (recursively), then cut every brick row that has become complete.
    void planesArrived(size_t k, int z0, int count) {
        LevelState<T>& level = levels_[k];
        for (int z = z0; z < z0 + count && level.downsampler; ++z) {
            const uint8_t* mask = sparse_ ? level.window.maskPlane(z) : nullptr;
            if (!level.downsampler->push(z, level.window.plane(z), mask)) continue;
            LevelState<T>& next = levels_[k + 1];
            size_t n = next.window.planeVoxels();
            int coarseZ = next.window.zEnd();
            BR_CHECK(next.window.hasRoomUpTo(coarseZ));
            std::memcpy(next.window.values(coarseZ), level.downsampler->coarse(), n * sizeof(T));
            if (sparse_) std::memcpy(next.window.mask(coarseZ), level.downsampler->coarseMask(), n);
            next.window.commit(1);
            planesArrived(k + 1, coarseZ, 1);
        }
        brk::forEachCompleteRow(level.layout, level.window, level.nextRow,
                                [&] { cutRow(k, level); });
    }

    void cutRow(size_t k, LevelState<T>& level) {
        const BrickLayout& layout = level.layout;
        int bz = level.nextRow;
        size_t firstBrick = layout.brickIndex({0, 0, bz});
        RegionGrid rowGrid = brk::rowRegionGrid(layout, bz, options_.regionSize);
        std::vector<BrickSlot>& row = level.rows[bz % 2];
        tbb::parallel_for(size_t(0), row.size(), [&](size_t i) {
            processBrick(k, level, level.window, layout.brickCoord(firstBrick + i), 0, row[i],
                         rowGrid);
        });
        writeRow(level, bz, firstBrick, rowGrid);
    }

    /// Cut, classify, regions, statistics, encode and checksum one brick (any thread), from
    /// `window` (the level's, or a band's whose row grid starts at brick row `bandY`).
    void processBrick(size_t k, const LevelState<T>& level, const brk::PlaneWindow<T>& window,
                      glm::ivec3 b, int bandY, BrickSlot& slot, RegionGrid& rowGrid) {
        const BrickLayout& layout = level.layout;
        const size_t count = layout.storedVoxels(), bytes = count * sizeof(T);
        const bool raw = options_.codec == brk::Codec::None;
        BrickRecord& r = slot.record;
        r = BrickRecord{};
        BrickKind kind = BrickKind::Data;
        float uniformValue = 0.0f;
        bool active = false;
        if (level.tiles && brk::uniformBrick(*level.tiles, layout, b, uniformValue, active)) {
            // Classified from the tiles; the slot's payload buffer is not kept for it (the
            // memory of the row then follows its data bricks).
            slot.stored = brk::LargeBuffer<uint8_t>(kDirect);
            kind = active ? BrickKind::Constant : BrickKind::Empty;
            r.kind = uint8_t(kind), r.constant = uniformValue;
            brk::accumulateStoredRegions<T>(kind, r.constant, nullptr, {b.x, b.y, 0}, layout,
                                            rowGrid);
            if (k == 0) addInteriorToStats(layout, b, kind, r.constant, nullptr);
            return;
        }
        std::vector<T>& scratch = scratch_.local();
        slot.stored.reserve(alignUp(brk::encodeBound(options_.codec, bytes), kDirect));
        if (!raw) scratch.resize(count);
        // The stored buffer of a brick is new[]-allocated, so aligned for any voxel type.
        T* voxels = raw ? reinterpret_cast<T*>(slot.stored.data()) : scratch.data();
        if constexpr (std::is_same_v<T, float>)
            active = level.tiles ? brk::gatherTiledBrick(*level.tiles, layout, b, voxels)
                                 : brk::gatherBrick(window, layout, b, voxels);
        else
            active = brk::gatherBrick(window, layout, b, voxels);

        if (brk::allSameBits(voxels, count)) {
            kind = active ? BrickKind::Constant : BrickKind::Empty;
            r.constant = float(voxels[0]);
        }
        r.kind = uint8_t(kind);
        // Regions of this row only: the row grid's z starts at the row's first region plane.
        brk::accumulateStoredRegions(kind, r.constant, voxels, {b.x, b.y - bandY, 0}, layout,
                                     rowGrid);
        if (k == 0) addInteriorToStats(layout, b, kind, r.constant, voxels);
        if (kind != BrickKind::Data) {
            // Sparse: a slot keeps a payload buffer only while it holds a Data brick, so that the
            // rows' memory follows their Data bricks, not every position the surface ever
            // crossed (a dense source fills every slot, and keeps them).
            if (level.tiles) slot.stored = brk::LargeBuffer<uint8_t>(kDirect);
            return;
        }

        const auto* voxelBytes = reinterpret_cast<const uint8_t*>(voxels);
        size_t packed = raw ? 0
                            : brk::encodePayload(options_.codec, options_.codecLevel, voxelBytes,
                                                 bytes, slot.stored.data());
        if (!raw && packed == 0) std::memcpy(slot.stored.data(), voxelBytes, bytes);
        r.codec = uint8_t(packed > 0 ? options_.codec : brk::Codec::None);
        r.storedSize = uint32_t(packed > 0 ? packed : bytes);
        r.checksum = brk::checksum(slot.stored.data(), r.storedSize);
        std::memset(slot.stored.data() + r.storedSize, 0,
                    alignUp(r.storedSize, kDirect) - r.storedSize);
    }

    /// Level-0 interior voxels (not the apron, not past the volume) into the value statistics.
    /// An Empty brick counts at its value, the background it stands for, as a Constant one does.
    void addInteriorToStats(const BrickLayout& layout, glm::ivec3 b, BrickKind kind, float constant,
                            const T* voxels) {
        if (kind != BrickKind::Data) {
            glm::ivec3 size = layout.interiorSize(b);
            stats_.addRepeated(constant, size_t(size.x) * size_t(size.y) * size_t(size.z));
            return;
        }
        stats_.addInterior(voxels, layout, b);
    }

    /// Payloads of the row in brick order, then its brick records in place; the regions of its
    /// Data bricks are appended to the level's.
    /// The payloads go out with one gathering write (no copy into a row buffer; padding from
    /// a block of zeros) on a thread of its own, while the next row is cut into the other set
    /// of slots; records are written here. One payload write at a time.
    void writeRow(LevelState<T>& level, int bz, uint64_t firstBrick, const RegionGrid& rowGrid) {
        std::vector<BrickSlot>& row = level.rows[bz % 2];
        std::vector<std::pair<const void*, size_t>> pieces;
        uint64_t cursor = nextPayload_;
        std::vector<BrickRecord> records(row.size());
        for (size_t i = 0; i < row.size(); ++i) {
            BrickSlot& slot = row[i];
            records[i] = slot.record;
            countBrick(level.info, slot);
            if (slot.record.kind != uint8_t(BrickKind::Data)) continue;
            records[i].regionBlock = nextRegionBlock(level);
            brk::appendBrickRegions(rowGrid, brk::rowBrick(level.layout, i), level.layout.brickSize,
                                    level.dataRegions);
            records[i].payloadOffset = cursor;
            uint64_t next = alignUp(cursor + slot.record.storedSize, options_.payloadAlignment);
            // The slot's own zero tail first (whole direct-I/O blocks), then the zero block.
            size_t own =
                size_t(std::min<uint64_t>(next - cursor, alignUp(slot.record.storedSize, kDirect)));
            pieces.emplace_back(slot.stored.data(), own);
            for (uint64_t pad = next - cursor - own; pad > 0;) {
                size_t n = size_t(std::min<uint64_t>(pad, kZeroBytes));
                pieces.emplace_back(zeros_.data(), n);
                pad -= n;
            }
            cursor = next;
        }
        finishPayloadWrite();  // the other set of slots is free again after this
        if (!pieces.empty())
            payloadWrite_ = std::async(
                std::launch::async,
                [this, at = nextPayload_, p = std::move(pieces)] { out_.writeGatherAt(at, p); });
        nextPayload_ = cursor;
        out_.writeAt(level.entry.brickTableOffset + firstBrick * sizeof(BrickRecord),
                     records.data(), records.size() * sizeof(BrickRecord));
    }

    /// The next Data brick's ordinal in its level (its block in the region section).
    static uint32_t nextRegionBlock(LevelState<T>& level) {
        uint64_t block = level.info.dataBricks - 1;  // countBrick() has counted this one
        if (block > UINT32_MAX)
            throw InputError("a level has over " + std::to_string(UINT32_MAX) +
                             " Data bricks, the format's limit (use a larger brick size)");
        return uint32_t(block);
    }

    /// Every level's Data-brick regions, level by level, after the payloads.
    void writeRegionSection() {
        static_assert(sizeof(glm::vec2) == brk::kRegionBytes);
        regionOffset_ = nextPayload_;
        brk::IncrementalChecksum sum;
        uint64_t at = regionOffset_;
        const size_t perBrick = brk::regionsPerBrick(options_.brickSize, options_.regionSize);
        std::vector<glm::vec2> blocks;
        for (LevelState<T>& level : levels_) {
            const uint64_t bytes = level.dataRegions.size() * brk::kRegionBytes;
            level.entry.regionsOffset = at;
            level.entry.regionCount = level.dataRegions.size();
            if (level.regionOrder.empty()) {
                out_.writeAt(at, level.dataRegions.data(), bytes);
                sum.update(level.dataRegions.data(), bytes);
            } else {
                // Cut out of index order (bands): the blocks in index order, a chunk at a time.
                uint64_t to = at;
                for (size_t i = 0, n = level.regionOrder.size(); i < n;) {
                    blocks.clear();
                    for (size_t end = std::min(n, i + 4096); i < end; ++i) {
                        const glm::vec2* block =
                            level.dataRegions.data() + size_t(level.regionOrder[i]) * perBrick;
                        blocks.insert(blocks.end(), block, block + perBrick);
                    }
                    const uint64_t chunk = blocks.size() * brk::kRegionBytes;
                    out_.writeAt(to, blocks.data(), chunk);
                    sum.update(blocks.data(), chunk);
                    to += chunk;
                }
            }
            at += bytes;
            level.dataRegions = {};
            level.regionOrder = {};
        }
        regionChecksum_ = sum.digest();
        regionSize_ = at - regionOffset_;
    }

    void finishPayloadWrite() {
        if (payloadWrite_.valid()) payloadWrite_.get();  // rethrows the write's IoError
    }

    static void countBrick(BrkLevelInfo& info, const BrickSlot& slot) {
        switch (BrickKind(slot.record.kind)) {
            case BrickKind::Empty:
                ++info.emptyBricks;
                break;
            case BrickKind::Constant:
                ++info.constantBricks;
                break;
            case BrickKind::Data:
                ++info.dataBricks;
                info.storedBytes += slot.record.storedSize;
                break;
        }
    }

    BrkMetadata metadata() const {
        BrkMetadata m;
        m.desc = desc_;
        m.histogram = stats_.finish();
        m.desc.valueMin = m.histogram.min, m.desc.valueMax = m.histogram.max;
        m.brickSize = options_.brickSize, m.apron = options_.apron,
        m.regionSize = options_.regionSize;
        m.codec = options_.codec;
        m.codecLevel = options_.codec == brk::Codec::Zstd ? options_.codecLevel : 0;
        m.lodFilter = lodFilter_;
        m.sparse = sparse_;
        m.background = source_.background();
        m.levelSet = levelSet_;
        m.payloadAlignment = options_.payloadAlignment;
        for (const LevelState<T>& level : levels_) m.levels.push_back(level.info);
        m.writer = std::string("brickray ") + version();
        return m;
    }

    /// Metadata after the payloads, the level directory, then the header that seals it all.
    uint64_t writeTrailer() {
        std::vector<LevelEntry> directory;
        for (const LevelState<T>& level : levels_) directory.push_back(level.entry);
        return brk::writeTrailer(out_, metadata(), directory,
                                 {indexOffset_, indexSize_, payloadOffset_, regionOffset_,
                                  regionSize_, regionChecksum_, options_.payloadAlignment});
    }

    VolumeSource& source_;
    const BrickingOptions& options_;
    brk::OutputFile& out_;
    VolumeDesc desc_;
    bool sparse_;
    bool tiled_;  // sparse f32 source through tiled windows (else the slab path)
    bool levelSet_;
    brk::LodFilter lodFilter_;
    brk::ValueStats stats_;
    std::vector<LevelState<T>> levels_;
    /// Banded passes: the brick rows per band of each level (empty: one pass of whole planes).
    std::vector<int> bands_;
    int bandPasses_ = 0;
    /// The banded passes' whole planes, for sources that cannot read rows (readSourceRows()).
    brk::LargeBuffer<T> wholePlanes_;
    /// Per thread: the gathered stored block of a brick to be compressed (reused).
    tbb::enumerable_thread_specific<std::vector<T>> scratch_;
    /// Float voxels of sources that cannot deliver the storage type (readPlanes()).
    static constexpr size_t kStagingBytes = size_t(4) << 20;
    static constexpr uint64_t kMarginBytes = uint64_t(12) << 20;  // chooseBands()
    std::vector<float> staging_;
    const uint64_t indexOffset_ = sizeof(brk::FileHeader);
    uint64_t indexSize_ = 0, payloadOffset_ = 0, nextPayload_ = 0;
    uint64_t regionOffset_ = 0, regionSize_ = 0, regionChecksum_ = 0;
    static constexpr size_t kDirect = brk::OutputFile::kDirectAlignment;
    static constexpr size_t kZeroBytes = size_t(64) << 10;
    brk::LargeBuffer<uint8_t> zeros_{kZeroBytes, kDirect};
    std::future<void> payloadWrite_;  // last: waited for (destroyed) before the slots
};

}  // namespace

int brkLevelCount(glm::ivec3 dims, int brickSize, int maxLevels) {
    int count = 1;
    while (glm::any(glm::greaterThan(dims, glm::ivec3(brickSize))) &&
           (maxLevels == 0 || count < maxLevels)) {
        dims = brk::halveDims(dims);
        ++count;
    }
    return count;
}

BrickingResult brickVolumeToFile(VolumeSource& source, const std::string& path,
                                 const BrickingOptions& options) {
    validate(options);
    VolumeDesc desc = source.desc();
    BrickLayout(desc.dims, options.brickSize, options.apron);  // throws for bad dims
    brk::OutputFile out(path, options.overwrite, options.syncToDisk);
    BrickingResult result = brk::withStorageType(
        desc.type, [&](auto t) { return SlabBricker<decltype(t)>(source, options, out).run(); });
    out.commit();
    return result;
}

}  // namespace brickray
