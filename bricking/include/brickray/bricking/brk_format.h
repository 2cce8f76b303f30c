/// @file brk_format.h
/// The on-disk layout of a .brk file: the fixed header, the level directory and the brick
/// records. docs/FORMAT.md specifies the file in full; these structs are that specification in
/// C++ (little-endian, no padding the compiler could choose: every field is naturally aligned
/// and the sizes are asserted), read and written with memcpy.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace brickray::brk {

static_assert(std::endian::native == std::endian::little,
              ".brk structs are memcpy'd: a big-endian port must byte-swap them");

/// The first 8 bytes of every .brk file.
inline constexpr char kMagic[8] = {'B', 'R', 'I', 'C', 'K', 'R', 'A', 'Y'};
/// The version this code writes and the only one it reads. Version 3: regions are stored for
/// Data bricks only, in a region section of their own after the payloads (an Empty or Constant
/// brick's regions are its constant). Version 2 stored a region grid over each level's whole
/// box in the index; version 1 drew Empty bricks transparent.
inline constexpr uint32_t kVersion = 3;
/// Default alignment of payloads (and of the first payload), so that they can be read with
/// O_DIRECT.
inline constexpr uint32_t kDefaultPayloadAlignment = 4096;

/// The largest brick size B the writer makes and the reader accepts: a brick's payload is
/// decoded into (B + 2A)^3 voxels, so the format's own limit bounds that buffer.
inline constexpr int kMaxBrickSize = 512;

/// Payload codec of one brick (a brick whose encoding would not shrink is stored with None).
enum class Codec : uint8_t { None = 0, Lz4 = 1, Zstd = 2 };
/// Filter that makes level k+1 from level k.
enum class LodFilter : uint8_t { Max = 0, Mean = 1 };

/// "none", "lz4", "zstd".
std::string_view codecName(Codec codec);
/// Parses a codec name; throws InputError on an unknown one.
Codec parseCodec(std::string_view name);
/// "max", "mean".
std::string_view lodFilterName(LodFilter filter);
/// Parses a filter name; throws InputError on an unknown one.
LodFilter parseLodFilter(std::string_view name);

/// The fixed header at offset 0 (128 bytes). Every offset is absolute in the file.
struct FileHeader {
    char magic[8];              ///< "BRICKRAY"
    uint32_t version;           ///< kVersion
    uint32_t headerSize;        ///< sizeof(FileHeader) = 128
    uint64_t indexOffset;       ///< level directory, then per level brick table + region grid
    uint64_t indexSize;         ///< bytes
    uint64_t indexChecksum;     ///< XXH3-64 of the index bytes
    uint64_t metadataOffset;    ///< JSON metadata block (UTF-8, no terminator)
    uint64_t metadataSize;      ///< bytes
    uint64_t metadataChecksum;  ///< XXH3-64 of the metadata bytes
    uint64_t payloadOffset;     ///< first payload byte (a multiple of payloadAlignment)
    uint64_t fileSize;          ///< total size of the file in bytes
    uint32_t levelCount;        ///< levels of detail, >= 1
    uint32_t payloadAlignment;  ///< every payload offset is a multiple of this (a power of two)
    uint64_t regionOffset;      ///< region section: every level's Data-brick regions
    uint64_t regionSize;        ///< bytes
    uint64_t regionChecksum;    ///< XXH3-64 of the region section
    uint8_t reserved[8];        ///< zero
    uint64_t headerChecksum;    ///< XXH3-64 of bytes [0, 120) of the header
};
static_assert(sizeof(FileHeader) == 128);
static_assert(offsetof(FileHeader, regionOffset) == 88);
static_assert(offsetof(FileHeader, headerChecksum) == 120);

/// One entry of the level directory (the start of the index), 64 bytes.
struct LevelEntry {
    uint32_t dims[3];           ///< voxels per axis of this level
    uint32_t regionDims[3];     ///< regions per axis of the level's box: ceil(dims / R)
    uint64_t brickTableOffset;  ///< absolute offset of brickCount BrickRecords
    uint64_t brickCount;        ///< ceil(dims.x/B) * ceil(dims.y/B) * ceil(dims.z/B)
    uint64_t regionsOffset;     ///< absolute offset of regionCount (min, max) float pairs
    uint64_t regionCount;       ///< Data bricks of the level * (B/R)^3
    uint8_t reserved[8];        ///< zero
};
static_assert(sizeof(LevelEntry) == 64);

/// One brick of a level's brick table (by BrickLayout::brickIndex, x fastest), 32 bytes.
struct BrickRecord {
    uint64_t payloadOffset;  ///< absolute; 0 for Empty and Constant bricks
    uint64_t checksum;       ///< XXH3-64 of the storedSize payload bytes; 0 without payload
    uint32_t storedSize;     ///< payload bytes as stored (after the codec)
    float constant;          ///< value of a Constant (or Empty) brick, in data units
    uint8_t kind;            ///< 0 Empty, 1 Constant, 2 Data (BrickKind)
    uint8_t codec;           ///< Codec of the payload (0 without payload)
    uint8_t reserved[2];     ///< zero
    uint32_t regionBlock;    ///< Data: its ordinal among the level's Data bricks; else 0
};
static_assert(offsetof(BrickRecord, regionBlock) == 28);
static_assert(sizeof(BrickRecord) == 32);

/// Bytes of one region of a region grid: a (min, max) pair of floats.
inline constexpr uint64_t kRegionBytes = 8;

/// Regions one Data brick stores: (B/R)^3, x fastest, the brick's region (0,0,0) first. Those
/// of a partial edge brick that lie beyond the level's box hold (+inf, -inf).
inline constexpr uint64_t regionsPerBrick(int brickSize, int regionSize) {
    const uint64_t n = uint64_t(brickSize / regionSize);
    return n * n * n;
}

}  // namespace brickray::brk
