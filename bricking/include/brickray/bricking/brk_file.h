/// @file brk_file.h
/// Reading a .brk file (docs/FORMAT.md): open validates the header, the metadata, the index and
/// the region section against their checksums and holds the brick tables and the Data bricks'
/// regions in memory (region grids over a level's box are built on request, at the size asked);
/// bricks are read on demand with pread, so one BrkFile serves many loader threads. Every
/// failure is an IoError naming the file and, where relevant, the level, brick and offset.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <brickray/bricking/brick_layout.h>
#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_format.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/volume.h>

namespace brickray {

/// The value histogram of level 0 (NaN excluded), over [valueMin, valueMax] of the volume.
struct BrkHistogram {
    double min = 0.0, max = 0.0;   ///< bin i covers [min + i*w, min + (i+1)*w), w = (max-min)/bins
    std::vector<uint64_t> counts;  ///< the last bin also holds max
};

/// What the metadata block says about one level.
struct BrkLevelInfo {
    glm::ivec3 dims{0};
    uint64_t dataBricks = 0, constantBricks = 0, emptyBricks = 0;
    uint64_t storedBytes = 0;  ///< payload bytes of the level as stored (no alignment padding)
};

/// The JSON metadata block, parsed.
struct BrkMetadata {
    VolumeDesc desc;  ///< of level 0; valueMin/valueMax are the stored voxels' range
    int brickSize = 32, apron = 1, regionSize = 8;
    brk::Codec codec = brk::Codec::Zstd;
    int codecLevel = 0;
    brk::LodFilter lodFilter = brk::LodFilter::Max;
    bool sparse = false;
    double background = 0.0;  ///< the value Empty bricks stand for (the source's background)
    bool levelSet = false;    ///< a signed distance field: the surface is the zero crossing
    uint32_t payloadAlignment = brk::kDefaultPayloadAlignment;
    std::vector<BrkLevelInfo> levels;
    BrkHistogram histogram;
    std::string writer;  ///< "brickray X.Y.Z"
};

/// An open .brk file.
class BrkFile {
  public:
    /// Opens and validates `path`; throws IoError naming the problem (bad magic, unsupported
    /// version, truncated at offset N, checksum mismatch, inconsistent index...).
    explicit BrkFile(const std::string& path);
    ~BrkFile();
    BrkFile(BrkFile&& other) noexcept;
    BrkFile& operator=(BrkFile&& other) noexcept;
    BrkFile(const BrkFile&) = delete;
    BrkFile& operator=(const BrkFile&) = delete;

    const std::string& path() const { return path_; }
    const BrkMetadata& metadata() const { return metadata_; }
    const brk::FileHeader& header() const { return header_; }
    int levelCount() const { return int(levels_.size()); }
    /// Description of a level (dims halve per level; spacing doubles accordingly).
    VolumeDesc desc(int level) const;
    const BrickLayout& layout(int level) const;
    /// The region grid of a level's box at `regionSize` voxels per region (a power-of-two
    /// multiple of the stored R, any size): Empty and Constant bricks give their constant, Data
    /// bricks their stored regions merged. Built directly at that size, in memory of the result
    /// (equal bit for bit to coarsenRegionGrid of the grid at R). Throws InputError for a level
    /// the file does not have or a size that is not such a multiple.
    RegionGrid regionGrid(int level, int regionSize) const;
    /// The (B/R)^3 stored regions of a Data brick (brk::regionsPerBrick, x fastest; those past
    /// the box are (+inf, -inf)). Throws InputError for a brick that is not Data.
    std::span<const glm::vec2> dataBrickRegions(int level, size_t brickIndex) const;
    const brk::BrickRecord& record(int level, size_t brickIndex) const;

    /// Reads one brick: checks the payload checksum and decodes it. Thread-safe.
    Brick readBrick(int level, size_t brickIndex) const;
    /// Every brick of a level in memory.
    BrickedVolume readBrickedVolume(int level) const;
    /// A level as a dense volume (interiors only; Empty bricks hold their constant).
    DenseVolume readDense(int level) const;

  private:
    /// A level's records and regions are views of the index and region sections as read (one
    /// read each, no copy), or of their own copies where a section's offset is not aligned.
    struct Level {
        BrickLayout layout;
        std::span<const brk::BrickRecord> records;
        std::span<const glm::vec2> dataRegions;  ///< regionsPerBrick per Data brick, in order
        std::vector<brk::BrickRecord> ownRecords;
        std::vector<glm::vec2> ownRegions;
    };
    void readHeader();
    void readMetadata();
    void readIndex();
    void checkLevel(int level) const;
    void mergeBrickRegions(int level, size_t brickIndex, RegionGrid& grid) const;
    std::vector<uint8_t> readAt(uint64_t offset, uint64_t size, const std::string& what) const;
    /// readAt into a buffer that is not zeroed first (the index and regions: 140 MB at 8192 wide).
    std::unique_ptr<uint8_t[]> readSection(uint64_t offset, uint64_t size,
                                           const std::string& what) const;
    void readInto(uint64_t offset, uint64_t size, uint8_t* bytes, const std::string& what) const;
    void checkWithinFile(uint64_t offset, uint64_t size, const std::string& what) const;

    std::string path_;
    int fd_ = -1;
    uint64_t actualSize_ = 0;
    brk::FileHeader header_{};
    BrkMetadata metadata_;
    std::vector<Level> levels_;
    std::unique_ptr<uint8_t[]> index_, regions_;  ///< the sections the levels view
};

/// What verifyBrkFile checked.
struct BrkVerifyReport {
    uint64_t bricks = 0;        ///< bricks read, checksummed and compared
    uint64_t payloadBytes = 0;  ///< stored payload bytes read
    uint64_t regions = 0;       ///< region min/max values recomputed
    uint64_t lodVoxels = 0;     ///< voxels of levels >= 1 compared against the filter
};

/// Called with (level-0 bytes done, total) while verifying.
using BrkVerifyProgress = std::function<void(uint64_t done, uint64_t total)>;

/// Checks every checksum, every brick's stored block (aprons included) against the interiors
/// of its neighbours (clamped at the border), every region min/max against a recomputation
/// and every level k+1 against the filter applied to level k, level by level and slab by slab
/// in bounded memory. Throws IoError naming the first bad brick (level, coordinates).
BrkVerifyReport verifyBrkFile(const std::string& path, const BrkVerifyProgress& progress = {});

}  // namespace brickray
