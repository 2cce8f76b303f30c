/// @file brk_file.cpp
/// The .brk reader. Opening validates everything that is small (header, metadata, index:
/// checksums, bounds, agreement between the level directory and the metadata) so that a
/// damaged file fails at open with a precise message; payloads are checked on every read.
#include <brickray/bricking/brk_file.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <utility>

#include <tbb/parallel_for.h>

#include <brickray/core/error.h>

#include "brk_metadata.h"
#include "brk_slabs.h"
#include "checksum.h"
#include "codec.h"

namespace brickray {
namespace {

std::string coords(glm::ivec3 b) {
    return "(" + std::to_string(b.x) + "," + std::to_string(b.y) + "," + std::to_string(b.z) + ")";
}

std::string brickName(const BrickLayout& layout, int level, size_t index) {
    return "brick " + coords(layout.brickCoord(index)) + " of level " + std::to_string(level);
}

/// True when [offset, offset + size) lies inside [begin, begin + length), without wrapping.
bool within(uint64_t offset, uint64_t size, uint64_t begin, uint64_t length) {
    return offset >= begin && size <= length && offset - begin <= length - size;
}

/// Checks a level's directory entry against the metadata and the index before anything is
/// sized by it: its dims and counts are the metadata's (computed in 64 bits, overflow
/// refused), its brick table lies inside the index and its regions inside the region section,
/// so the memory they take is bounded by the file. (That the region count is the level's Data
/// bricks' is checked by checkLevel, once the records are read.)
void checkLevelEntry(const std::string& path, const brk::FileHeader& header,
                     const BrkMetadata& metadata, const std::string& name, const brk::LevelEntry& e,
                     glm::ivec3 dims) {
    const int64_t B = metadata.brickSize, R = metadata.regionSize;
    uint64_t bricks = 1;
    bool overflow = false;
    for (int a = 0; a < 3; ++a) {
        const int64_t regionDims = (int64_t(dims[a]) + R - 1) / R;
        if (int64_t(e.dims[a]) != dims[a] || int64_t(e.regionDims[a]) != regionDims)
            throw IoError(path, name + ": the index and the metadata disagree on the dims");
        overflow |= __builtin_mul_overflow(bricks, uint64_t((dims[a] + B - 1) / B), &bricks);
    }
    if (overflow || e.brickCount != bricks)
        throw IoError(path, name + ": wrong brick count in the index");
    auto inSection = [](uint64_t offset, uint64_t count, uint64_t bytesEach, uint64_t begin,
                        uint64_t length) {
        return count <= length / bytesEach && within(offset, count * bytesEach, begin, length);
    };
    if (!inSection(e.brickTableOffset, e.brickCount, sizeof(brk::BrickRecord), header.indexOffset,
                   header.indexSize))
        throw IoError(path, name + " brick table lies outside the index");
    if (!inSection(e.regionsOffset, e.regionCount, brk::kRegionBytes, header.regionOffset,
                   header.regionSize))
        throw IoError(path, name + " regions lie outside the region section");
}

/// `count` Ts at `bytes`: a view when `bytes` is aligned for T (a writer's sections always
/// are), else a copy held in `own`.
template <typename T>
std::span<const T> viewOrCopy(const uint8_t* bytes, uint64_t count, std::vector<T>& own) {
    if (count == 0) return {};
    if (reinterpret_cast<uintptr_t>(bytes) % alignof(T) == 0)
        return {reinterpret_cast<const T*>(bytes), size_t(count)};
    own.resize(size_t(count));
    std::memcpy(own.data(), bytes, size_t(count) * sizeof(T));
    return own;
}

}  // namespace

BrkFile::BrkFile(const std::string& path) : path_(path) {
    // Non-blocking, so that a FIFO given as the file is refused by fstat below instead of
    // blocking the open; a regular file's reads ignore the flag.
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw IoError(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd_);
        throw IoError(path, "not a regular file");
    }
    actualSize_ = uint64_t(st.st_size);
    try {
        readHeader();
        readMetadata();
        readIndex();
    } catch (...) {
        ::close(fd_);
        throw;
    }
}

BrkFile::~BrkFile() {
    if (fd_ >= 0) ::close(fd_);
}

BrkFile::BrkFile(BrkFile&& other) noexcept {
    *this = std::move(other);
}

BrkFile& BrkFile::operator=(BrkFile&& other) noexcept {
    if (this == &other) return *this;
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    actualSize_ = other.actualSize_;
    header_ = other.header_;
    metadata_ = std::move(other.metadata_);
    levels_ = std::move(other.levels_);
    index_ = std::move(other.index_);  // the levels' views move with their buffers
    regions_ = std::move(other.regions_);
    return *this;
}

std::vector<uint8_t> BrkFile::readAt(uint64_t offset, uint64_t size,
                                     const std::string& what) const {
    checkWithinFile(offset, size, what);
    std::vector<uint8_t> bytes(size);
    readInto(offset, size, bytes.data(), what);
    return bytes;
}

std::unique_ptr<uint8_t[]> BrkFile::readSection(uint64_t offset, uint64_t size,
                                                const std::string& what) const {
    checkWithinFile(offset, size, what);
    std::unique_ptr<uint8_t[]> bytes(new uint8_t[std::max<uint64_t>(size, 1)]);
    readInto(offset, size, bytes.get(), what);
    return bytes;
}

void BrkFile::checkWithinFile(uint64_t offset, uint64_t size, const std::string& what) const {
    // Checked before a buffer is allocated: nothing read is larger than the file.
    if (!within(offset, size, 0, actualSize_))
        throw IoError(path_,
                      "truncated at offset " + std::to_string(actualSize_) + " (expected " +
                          std::to_string(offset > UINT64_MAX - size ? UINT64_MAX : offset + size) +
                          " bytes for " + what + ")");
}

void BrkFile::readInto(uint64_t offset, uint64_t size, uint8_t* bytes,
                       const std::string& what) const {
    size_t done = 0;
    while (done < size) {
        ssize_t n = ::pread(fd_, bytes + done, size - done, off_t(offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0)
            throw IoError(path_, "cannot read " + what + " at offset " +
                                     std::to_string(offset + done) + ": " + std::strerror(errno));
        if (n == 0)
            throw IoError(path_, "truncated at offset " + std::to_string(offset + done) +
                                     " (expected " + std::to_string(offset + size) + " bytes for " +
                                     what + ")");
        done += size_t(n);
    }
}

void BrkFile::readHeader() {
    size_t magicBytes = size_t(std::min<uint64_t>(actualSize_, sizeof(brk::kMagic)));
    // An empty file has no magic to compare (and memcmp of an empty vector's null data is
    // undefined): it is reported as truncated by the header read below.
    if (magicBytes > 0 &&
        std::memcmp(readAt(0, magicBytes, "the magic").data(), brk::kMagic, magicBytes) != 0)
        throw IoError(path_, "bad magic (not a .brk file)");
    std::vector<uint8_t> bytes = readAt(0, sizeof(header_), "the header");
    std::memcpy(&header_, bytes.data(), sizeof(header_));
    if (header_.version == 1)
        throw IoError(path_,
                      "format version 1 (an older brickray, whose Empty bricks were drawn "
                      "transparent whatever the transfer function); brick the source "
                      "again to get version " +
                          std::to_string(brk::kVersion));
    if (header_.version == 2)
        throw IoError(path_,
                      "format version 2 (region grids over the whole box), rebrick with this "
                      "version to get version " +
                          std::to_string(brk::kVersion));
    if (header_.version != brk::kVersion)
        throw IoError(path_, "unsupported version " + std::to_string(header_.version) +
                                 " (this build reads version " + std::to_string(brk::kVersion) +
                                 ")");
    if (header_.headerSize != sizeof(brk::FileHeader))
        throw IoError(path_, "bad header size " + std::to_string(header_.headerSize));
    if (brk::checksum(&header_, offsetof(brk::FileHeader, headerChecksum)) !=
        header_.headerChecksum)
        throw IoError(path_, "checksum mismatch in the header at offset 0");
    if (actualSize_ < header_.fileSize)
        throw IoError(path_, "truncated at offset " + std::to_string(actualSize_) + " (expected " +
                                 std::to_string(header_.fileSize) + " bytes)");
    if (actualSize_ > header_.fileSize)
        throw IoError(path_, "file has " + std::to_string(actualSize_) +
                                 " bytes, the header says " + std::to_string(header_.fileSize));
    auto inside = [&](uint64_t offset, uint64_t size) {
        return offset >= sizeof(header_) && offset + size >= offset &&
               offset + size <= header_.fileSize;
    };
    uint32_t a = header_.payloadAlignment;
    if (!inside(header_.indexOffset, header_.indexSize) ||
        !inside(header_.metadataOffset, header_.metadataSize) ||
        !inside(header_.regionOffset, header_.regionSize) || header_.levelCount < 1 || a == 0 ||
        (a & (a - 1)) != 0 || header_.payloadOffset < header_.indexOffset + header_.indexSize ||
        header_.payloadOffset > header_.regionOffset ||
        header_.regionOffset + header_.regionSize > header_.metadataOffset)
        throw IoError(path_, "header describes sections outside the file");
}

void BrkFile::readMetadata() {
    std::vector<uint8_t> bytes =
        readAt(header_.metadataOffset, header_.metadataSize, "the metadata");
    if (brk::checksum(bytes.data(), bytes.size()) != header_.metadataChecksum)
        throw IoError(path_, "checksum mismatch in the metadata at offset " +
                                 std::to_string(header_.metadataOffset));
    metadata_ = brk::metadataFromJson(std::string(bytes.begin(), bytes.end()), path_);
    const BrkMetadata& m = metadata_;
    try {
        BrickLayout(m.desc.dims, m.brickSize, m.apron);
        RegionGrid(glm::ivec3(1), m.regionSize);
    } catch (const InputError& e) {
        throw IoError(path_, std::string("metadata: ") + e.what());
    }
    if (m.apron < 1 || m.brickSize % m.regionSize != 0 || m.levels.size() != header_.levelCount)
        throw IoError(path_,
                      "metadata disagrees with the format (apron, region size or level count)");
    // The brick size bounds the buffer every Data brick is decoded into.
    if (m.brickSize > brk::kMaxBrickSize)
        throw IoError(path_, "metadata: brick size " + std::to_string(m.brickSize) +
                                 " is beyond the format's " + std::to_string(brk::kMaxBrickSize));
    // The brick grid is computed in int: dims + B - 1 must not wrap.
    if (glm::any(glm::greaterThan(m.desc.dims, glm::ivec3(INT_MAX - m.brickSize))))
        throw IoError(path_, "metadata: dims " + coords(m.desc.dims) + " are too large");
}

void BrkFile::readIndex() {
    // Each section is read once into memory that is not zeroed first, and the levels view it
    // (at 8192 wide the records are 124 MB: a zeroed buffer and a copy would touch them twice
    // more).
    index_ = readSection(header_.indexOffset, header_.indexSize, "the index");
    const uint8_t* index = index_.get();
    if (brk::checksum(index, header_.indexSize) != header_.indexChecksum)
        throw IoError(path_, "checksum mismatch in the index at offset " +
                                 std::to_string(header_.indexOffset));
    auto section = [&](uint64_t offset, uint64_t size, const std::string& what) {
        if (!within(offset, size, header_.indexOffset, header_.indexSize))
            throw IoError(path_, what + " lies outside the index");
        return index + (offset - header_.indexOffset);
    };
    regions_ = readSection(header_.regionOffset, header_.regionSize, "the region section");
    const uint8_t* regions = regions_.get();
    if (brk::checksum(regions, header_.regionSize) != header_.regionChecksum)
        throw IoError(path_, "checksum mismatch in the region section at offset " +
                                 std::to_string(header_.regionOffset));
    glm::ivec3 dims = metadata_.desc.dims;
    for (uint32_t k = 0; k < header_.levelCount; ++k, dims = brk::halveDims(dims)) {
        brk::LevelEntry e;
        std::memcpy(&e,
                    section(header_.indexOffset + k * sizeof(e), sizeof(e), "the level directory"),
                    sizeof(e));
        std::string name = "level " + std::to_string(k);
        checkLevelEntry(path_, header_, metadata_, name, e, dims);
        Level level{BrickLayout(dims, metadata_.brickSize, metadata_.apron), {}, {}, {}, {}};
        level.records = viewOrCopy<brk::BrickRecord>(
            section(e.brickTableOffset, e.brickCount * sizeof(brk::BrickRecord),
                    name + " brick table"),
            e.brickCount, level.ownRecords);
        // Inside the section: checkLevelEntry checked it.
        level.dataRegions = viewOrCopy<glm::vec2>(
            regions + (e.regionsOffset - header_.regionOffset), e.regionCount, level.ownRegions);
        levels_.push_back(std::move(level));
        checkLevel(int(k));
    }
}

void BrkFile::checkLevel(int k) const {
    const Level& level = levels_[size_t(k)];
    size_t storedBytes = level.layout.storedVoxels() * voxelTypeSize(metadata_.desc.type);
    uint64_t dataBricks = 0;
    for (size_t i = 0; i < level.records.size(); ++i) {
        const brk::BrickRecord& r = level.records[i];
        if (r.kind > uint8_t(BrickKind::Data) || r.codec > uint8_t(brk::Codec::Zstd))
            throw IoError(path_,
                          brickName(level.layout, k, i) + ": bad kind or codec in the index");
        const bool data = r.kind == uint8_t(BrickKind::Data);
        if (r.regionBlock != (data ? dataBricks : 0))
            throw IoError(path_, brickName(level.layout, k, i) + ": region block " +
                                     std::to_string(r.regionBlock) + ", expected " +
                                     std::to_string(data ? dataBricks : 0));
        if (!data) continue;
        ++dataBricks;
        bool inPayloads = r.storedSize > 0 &&
                          within(r.payloadOffset, r.storedSize, header_.payloadOffset,
                                 header_.regionOffset - header_.payloadOffset) &&
                          r.payloadOffset % header_.payloadAlignment == 0;
        bool rawSizeOk = r.codec != uint8_t(brk::Codec::None) || r.storedSize == storedBytes;
        if (!inPayloads || !rawSizeOk)
            throw IoError(path_, brickName(level.layout, k, i) + ": payload offset " +
                                     std::to_string(r.payloadOffset) + " size " +
                                     std::to_string(r.storedSize) + " is not a valid payload");
        const brk::Codec codec = brk::Codec(r.codec);
        if (storedBytes > brk::maxDecodedSize(codec, r.storedSize))
            throw IoError(path_, brickName(level.layout, k, i) + ": a " +
                                     std::to_string(r.storedSize) + "-byte " +
                                     std::string(brk::codecName(codec)) +
                                     " payload cannot decode to the brick's " +
                                     std::to_string(storedBytes) + " bytes");
    }
    const uint64_t perBrick = brk::regionsPerBrick(metadata_.brickSize, metadata_.regionSize);
    if (level.dataRegions.size() != dataBricks * perBrick)
        throw IoError(path_, "level " + std::to_string(k) + " stores " +
                                 std::to_string(level.dataRegions.size()) + " regions, its " +
                                 std::to_string(dataBricks) + " Data bricks have " +
                                 std::to_string(dataBricks * perBrick));
}

VolumeDesc BrkFile::desc(int level) const {
    VolumeDesc d = metadata_.desc;
    d.dims = layout(level).volumeDims;
    d.spacing = metadata_.desc.spacing * std::ldexp(1.0, level);  // level k voxel = 2^k voxels
    return d;
}

const BrickLayout& BrkFile::layout(int level) const {
    if (level < 0 || level >= levelCount())
        throw InputError(path_ + ": no level " + std::to_string(level) + " (the file has " +
                         std::to_string(levelCount()) + ")");
    return levels_[size_t(level)].layout;
}

const brk::BrickRecord& BrkFile::record(int level, size_t brickIndex) const {
    layout(level);  // throws for a level the file does not have
    std::span<const brk::BrickRecord> records = levels_[size_t(level)].records;
    if (brickIndex >= records.size())
        throw InputError(path_ + ": no brick " + std::to_string(brickIndex) + " in level " +
                         std::to_string(level));
    return records[brickIndex];
}

Brick BrkFile::readBrick(int level, size_t brickIndex) const {
    layout(level);
    const brk::BrickRecord& r = record(level, brickIndex);
    const BrickLayout& lay = levels_[size_t(level)].layout;
    Brick brick;
    brick.kind = BrickKind(r.kind);
    brick.constant = r.constant;
    if (brick.kind != BrickKind::Data) return brick;
    std::string name = brickName(lay, level, brickIndex);
    std::vector<uint8_t> stored = readAt(r.payloadOffset, r.storedSize, name);
    if (brk::checksum(stored.data(), stored.size()) != r.checksum)
        throw IoError(path_, "checksum mismatch in " + name + " at offset " +
                                 std::to_string(r.payloadOffset));
    brick.constant = 0.0f;
    const size_t decodedBytes = lay.storedVoxels() * voxelTypeSize(metadata_.desc.type);
    const uint64_t claimed =
        brk::claimedDecodedSize(brk::Codec(r.codec), stored.data(), stored.size());
    if (claimed != brk::kUnclaimedSize && claimed != decodedBytes)
        throw IoError(path_, "cannot decode " + name + " at offset " +
                                 std::to_string(r.payloadOffset) + ": its zstd frame claims " +
                                 std::to_string(claimed) + " bytes, the brick holds " +
                                 std::to_string(decodedBytes));
    brick.payload.resize(decodedBytes);
    if (!brk::decodePayload(brk::Codec(r.codec), stored.data(), stored.size(), brick.payload.data(),
                            brick.payload.size()))
        throw IoError(path_, "cannot decode " + name + " at offset " +
                                 std::to_string(r.payloadOffset) + " (codec " +
                                 std::string(brk::codecName(brk::Codec(r.codec))) + ")");
    return brick;
}

BrickedVolume BrkFile::readBrickedVolume(int level) const {
    BrickedVolume out;
    out.desc = desc(level);
    out.layout = layout(level);
    out.bricks.resize(out.layout.brickCount());
    tbb::parallel_for(size_t(0), out.bricks.size(),
                      [&](size_t i) { out.bricks[i] = readBrick(level, i); });
    return out;
}

DenseVolume BrkFile::readDense(int level) const {
    const BrickLayout& lay = layout(level);
    DenseVolume volume(lay.volumeDims, metadata_.desc.type);
    volume.desc() = desc(level);
    tbb::parallel_for(size_t(0), lay.brickCount(), [&](size_t i) {
        Brick brick = readBrick(level, i);
        glm::ivec3 b = lay.brickCoord(i), origin = lay.brickOrigin(b), size = lay.interiorSize(b);
        for (int z = 0; z < size.z; ++z)
            for (int y = 0; y < size.y; ++y)
                for (int x = 0; x < size.x; ++x)
                    volume.at(origin.x + x, origin.y + y, origin.z + z) =
                        brick.kind == BrickKind::Data
                            ? decodeVoxel(volume.desc().type, brick.payload.data(),
                                          lay.interiorIndex({x, y, z}))
                            : brick.constant;
    });
    return volume;
}

}  // namespace brickray
