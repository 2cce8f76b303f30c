// libFuzzer harness: the .brk open, read and verify path (BrkFile, readBrick, verifyBrkFile).
// Input: one control byte, then the file. Control bit 0 recomputes every checksum the file
// carries (header, metadata, index, regions, payloads) before it is written, and bit 1 also sets
// fileSize to the actual size, so that mutations reach the metadata, index and codec checks
// behind the checksums instead of stopping at the first mismatch; with bit 0 clear the file is
// written as it came (the checksum checks themselves).
#include <algorithm>
#include <cstring>

#include <brickray/bricking/brk_file.h>

#include "checksum.h"
#include "fuzz_util.h"

namespace brickray::fuzz {
namespace {

// The largest brick readBrick decodes here ((B + 2A)^3 x type size): B = 512 decodes 543 MB,
// legitimately (docs/RELIABILITY.md), which is more than a fuzzing run should spend.
constexpr uint64_t kMaxBrickBytes = uint64_t(1) << 22;
// verifyBrkFile keeps brick-row windows of level-0 planes; beyond this it is not run.
constexpr uint64_t kMaxVerifyVoxels = uint64_t(1) << 20;
constexpr uint64_t kMaxRecords = 4096;

template <typename T>
bool inside(const std::string& file, uint64_t offset, uint64_t count = 1) {
    return offset <= file.size() && count <= (file.size() - offset) / sizeof(T);
}

void repairPayloadChecksums(std::string& file, const brk::FileHeader& h) {
    for (uint64_t level = 0; level < std::min<uint64_t>(h.levelCount, 32); ++level) {
        uint64_t at = h.indexOffset + level * sizeof(brk::LevelEntry);
        if (!inside<brk::LevelEntry>(file, at)) return;
        brk::LevelEntry e;
        std::memcpy(&e, file.data() + at, sizeof e);
        uint64_t count = std::min(e.brickCount, kMaxRecords);
        if (!inside<brk::BrickRecord>(file, e.brickTableOffset, count)) continue;
        for (uint64_t i = 0; i < count; ++i) {
            char* rec = file.data() + e.brickTableOffset + i * sizeof(brk::BrickRecord);
            brk::BrickRecord r;
            std::memcpy(&r, rec, sizeof r);
            if (r.storedSize == 0 || !inside<char>(file, r.payloadOffset, r.storedSize)) continue;
            r.checksum = brk::checksum(file.data() + r.payloadOffset, r.storedSize);
            std::memcpy(rec, &r, sizeof r);
        }
    }
}

void repairChecksums(std::string& file, bool fixFileSize) {
    brk::FileHeader h;
    if (file.size() < sizeof h) return;
    std::memcpy(&h, file.data(), sizeof h);
    if (fixFileSize) h.fileSize = file.size();
    repairPayloadChecksums(file, h);
    if (inside<char>(file, h.metadataOffset, h.metadataSize))
        h.metadataChecksum = brk::checksum(file.data() + h.metadataOffset, h.metadataSize);
    if (inside<char>(file, h.indexOffset, h.indexSize))
        h.indexChecksum = brk::checksum(file.data() + h.indexOffset, h.indexSize);
    if (inside<char>(file, h.regionOffset, h.regionSize))
        h.regionChecksum = brk::checksum(file.data() + h.regionOffset, h.regionSize);
    h.headerChecksum = brk::checksum(&h, offsetof(brk::FileHeader, headerChecksum));
    std::memcpy(file.data(), &h, sizeof h);
}

uint64_t storedBrickBytes(const BrkMetadata& m) {
    uint64_t edge = uint64_t(m.brickSize + 2 * m.apron);
    return edge * edge * edge * voxelTypeSize(m.desc.type);
}

void readEveryBrick(const BrkFile& brk) {
    if (storedBrickBytes(brk.metadata()) > kMaxBrickBytes) return;
    for (int level = 0; level < brk.levelCount(); ++level) {
        size_t count = std::min<size_t>(brk.layout(level).brickCount(), kMaxRecords);
        for (size_t i = 0; i < count; ++i) expectOnlyErrors([&] { brk.readBrick(level, i); });
    }
}

}  // namespace
}  // namespace brickray::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray;
    using namespace brickray::fuzz;
    if (size < 1) return 0;
    std::string file(asText(data + 1, size - 1));
    if (data[0] & 1) repairChecksums(file, data[0] & 2);
    clearScratch();
    std::string path = writeScratch("input.brk", file);
    bool verify = false;
    expectOnlyErrors([&] {
        BrkFile brk(path);
        readEveryBrick(brk);
        verify = brk.metadata().desc.voxelCount() <= kMaxVerifyVoxels &&
                 storedBrickBytes(brk.metadata()) <= kMaxBrickBytes;
        // Region grids over the box: at the stored size and at the brick size (merged).
        for (int k = 0; verify && k < brk.levelCount(); ++k) {
            brk.regionGrid(k, brk.metadata().regionSize);
            brk.regionGrid(k, brk.metadata().brickSize);
        }
    });
    if (verify) expectOnlyErrors([&] { verifyBrkFile(path); });
    return 0;
}
