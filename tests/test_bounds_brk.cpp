// .brk files that claim more than they hold (docs/RELIABILITY.md, ".brk files"): a small
// good file, edited and resealed, opened and read in full in a child process under the limits
// of bounds_test_util.h, must fail with one short printable line that names the file.
#include <gtest/gtest.h>
#include <xxhash.h>

#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>

#include "bounds_test_util.h"

namespace brickray {
namespace {

using test::expectCleanError;
using test::folder;
using test::writeBytes;

/// A small .brk file's bytes, edited and resealed (checksums recomputed) by the tests.
struct BrkBytes {
    std::string bytes;

    template <typename T>
    T at(size_t offset) const {
        T value;
        std::memcpy(&value, bytes.data() + offset, sizeof(T));
        return value;
    }
    template <typename T>
    void put(size_t offset, const T& value) {
        std::memcpy(bytes.data() + offset, &value, sizeof(T));
    }
    brk::FileHeader header() const { return at<brk::FileHeader>(0); }
    /// Sets one metadata field (the metadata is the last section).
    void setMetadata(const char* key, const nlohmann::json& value) {
        brk::FileHeader h = header();
        auto metadata = nlohmann::json::parse(bytes.substr(h.metadataOffset, h.metadataSize));
        metadata[key] = value;
        std::string text = metadata.dump(1);
        bytes = bytes.substr(0, h.metadataOffset) + text;
        h.metadataSize = text.size(), h.fileSize = bytes.size();
        h.metadataChecksum = XXH3_64bits(text.data(), text.size());
        reseal(h);
    }
    /// Edits the record of level 0's first Data brick stored with `codec`.
    void editDataRecord(brk::Codec codec, const std::function<void(brk::BrickRecord&)>& edit) {
        auto level = at<brk::LevelEntry>(header().indexOffset);
        for (size_t i = 0; i < level.brickCount; ++i) {
            size_t offset = level.brickTableOffset + i * sizeof(brk::BrickRecord);
            auto r = at<brk::BrickRecord>(offset);
            if (r.kind != uint8_t(BrickKind::Data) || r.codec != uint8_t(codec)) continue;
            edit(r);
            put(offset, r);
            return reseal(header());
        }
        ADD_FAILURE() << "no Data brick stored with " << brk::codecName(codec);
    }
    void reseal(brk::FileHeader h) {
        h.indexChecksum = XXH3_64bits(bytes.data() + h.indexOffset, h.indexSize);
        h.headerChecksum = XXH3_64bits(&h, offsetof(brk::FileHeader, headerChecksum));
        put(0, h);
    }
};

/// gen:vessels bricked with `codec` and B = `brickSize` into `dir`; its bytes.
BrkBytes goodBrk(const std::string& dir, brk::Codec codec, int brickSize = 16) {
    std::unique_ptr<VolumeSource> source = openVolumeSource("gen:vessels:40");
    BrickingOptions o;
    o.brickSize = brickSize, o.codec = codec, o.syncToDisk = false;
    std::string path = dir + "/good_" + std::string(brk::codecName(codec)) + ".brk";
    brickVolumeToFile(*source, path, o);
    std::ifstream in(path, std::ios::binary);
    return {std::string((std::istreambuf_iterator<char>(in)), {})};
}

/// Writes `brk` to `path`: opening it and reading every brick must fail saying `what`.
void expectRefused(const BrkBytes& brk, const std::string& path, const std::string& what) {
    writeBytes(path, brk.bytes);
    expectCleanError(
        [&] {
            BrkFile file(path);
            for (int k = 0; k < file.levelCount(); ++k)
                for (size_t i = 0; i < file.layout(k).brickCount(); ++i) file.readBrick(k, i);
        },
        path, {what});
}

TEST(Bounds, BrkMetadataDimsBeyondTheIndexAreRefusedBeforeAllocating) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    brk.setMetadata("dims", {8388608, 8388608, 8});  // 2^40 regions of 8 bytes: 8 TiB
    expectRefused(brk, dir + "/dims.brk", "disagree on the dims");
}

TEST(Bounds, BrkBrickSizeBeyondTheFormatIsRefused) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    brk.setMetadata("brick_size", 1024);  // a 1026^3 decode buffer per Data brick
    expectRefused(brk, dir + "/brick_size.brk", "brick size 1024");
}

TEST(Bounds, BrkPayloadOffsetThatWrapsIsRefusedAtOpen) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    const uint64_t alignment = brk.header().payloadAlignment;
    // Aligned, and offset + size wraps past 2^64 to 16.
    brk.editDataRecord(brk::Codec::Zstd, [&](brk::BrickRecord& r) {
        r.payloadOffset = UINT64_MAX - alignment + 1, r.storedSize = uint32_t(alignment + 16);
    });
    expectRefused(brk, dir + "/wrap.brk", "is not a valid payload");
}

TEST(Bounds, BrkZstdFrameClaimingATerabyteIsRefusedBeforeDecoding) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    // A zstd frame: magic, single segment with an 8-byte content size of 2^40, one last RLE
    // block of 128 KiB.
    std::string frame = {'\x28', '\xb5', '\x2f', '\xfd', '\xe0'};
    for (int i = 0; i < 8; ++i) frame += char((uint64_t(1) << 40) >> (8 * i));
    frame += {'\x03', '\x00', '\x10', '\x00'};
    brk.editDataRecord(brk::Codec::Zstd, [&](brk::BrickRecord& r) {
        std::memcpy(brk.bytes.data() + r.payloadOffset, frame.data(), frame.size());
        r.storedSize = uint32_t(frame.size());
        r.checksum = XXH3_64bits(frame.data(), frame.size());
    });
    expectRefused(brk, dir + "/claim.brk", "claims 1099511627776 bytes");
}

TEST(Bounds, BrkPayloadTooSmallForItsBrickIsRefusedAtOpen) {
    std::string dir = folder();
    // LZ4 decodes at most 255 bytes per stored byte, zstd 32768: bricks of 18^3 and 66^3 bytes.
    for (auto [codec, brickSize] :
         {std::pair(brk::Codec::Lz4, 16), std::pair(brk::Codec::Zstd, 64)}) {
        BrkBytes brk = goodBrk(dir, codec, brickSize);
        brk.editDataRecord(codec, [&](brk::BrickRecord& r) {
            r.storedSize = 1;
            r.checksum = XXH3_64bits(brk.bytes.data() + r.payloadOffset, 1);
        });
        expectRefused(brk, dir + "/small_" + std::string(brk::codecName(codec)) + ".brk",
                      "cannot decode to the brick's");
    }
}

}  // namespace
}  // namespace brickray
