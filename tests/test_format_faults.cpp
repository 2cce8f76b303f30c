// The .brk format under faults: truncation anywhere and flipped bits detected by the reader
// and by verify, refused old versions, wrong aprons and levels behind valid checksums found by
// verify, failures that leave no file behind, and peak memory that does not grow with Z.
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>

#include <gtest/gtest.h>
#include <xxhash.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <tuple>

#include <brickray/core/error.h>

#include "format_test_util.h"
#include "test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;
using test::brickToFile;
using test::DenseSource;
using test::errorOf;
using test::Format;
using test::makeVolume;
using test::outPath;
using test::peakRssKiB;
using test::readAll;
using test::writeAll;

// ---- corruption ------------------------------------------------------------------------------

TEST_F(Format, GoodFileVerifies) {
    makeGoodFile();
    BrkVerifyReport report = verifyBrkFile(good_);
    EXPECT_EQ(report.bricks, 3u * 3u * 2u + 2u * 2u + 1u);
    EXPECT_GT(report.lodVoxels, 0u);
}

TEST_F(Format, TruncationAnywhereIsDetected) {
    makeGoodFile();
    std::vector<uint64_t> offsets = {0,
                                     5,
                                     64,
                                     127,
                                     128,
                                     header_.indexOffset + 70,
                                     header_.payloadOffset - 1,
                                     header_.payloadOffset,
                                     header_.metadataOffset - 1,
                                     header_.metadataOffset,
                                     header_.fileSize - 1};
    for (int i = 1; offsets.size() < 20; ++i)
        offsets.push_back(header_.payloadOffset +
                          (header_.metadataOffset - header_.payloadOffset) * uint64_t(i) / 10);
    for (uint64_t at : offsets) {
        SCOPED_TRACE("truncated at " + std::to_string(at));
        writeAll(bad_, bytes_.substr(0, at));
        expectDetected("truncated at offset " + std::to_string(at));
    }
}

TEST_F(Format, FlippedBitsAreDetected) {
    makeGoodFile();
    struct Case {
        uint64_t offset;
        std::string what;
    };
    brk::BrickRecord r = recordOf(0, 4);
    ASSERT_EQ(r.kind, uint8_t(BrickKind::Data));
    std::vector<Case> cases = {
        {0, "bad magic"},
        {9, "unsupported version"},
        {40, "checksum mismatch in the header"},
        {header_.indexOffset + 3, "checksum mismatch in the index"},
        {header_.metadataOffset + 10, "checksum mismatch in the metadata"},
        {header_.regionOffset + 5, "checksum mismatch in the region section"},
        {r.payloadOffset + 777, "checksum mismatch in brick (1,1,0) of level 0 at offset " +
                                    std::to_string(r.payloadOffset)}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        std::string bytes = bytes_;
        bytes[c.offset] = char(bytes[c.offset] ^ 0x10);
        writeAll(bad_, bytes);
        expectDetected(c.what);
    }
}

TEST_F(Format, OlderVersionsAreRefusedWithWhatToDo) {
    // Version 1 drew Empty bricks transparent and recorded no background: a later reader must
    // not draw such a file as if its Empty bricks held their value. Version 2 stored region
    // grids over the whole box where version 3 has its region section.
    makeGoodFile();
    for (auto [version, what] :
         {std::pair{1u, "brick the source again"}, std::pair{2u, "rebrick with this version"}}) {
        std::string bytes = bytes_;
        uint32_t v = version;
        std::memcpy(bytes.data() + offsetof(brk::FileHeader, version), &v, sizeof v);
        writeAll(bad_, bytes);
        expectDetected("format version " + std::to_string(version));
        expectDetected(what);
    }
}

TEST_F(Format, RegionBlocksOutOfOrderAreRefusedAtOpen) {
    // Two Data bricks' region blocks swapped, the index resealed: only the order check sees it.
    makeGoodFile();
    std::string bytes = bytes_;
    brk::LevelEntry e;
    std::memcpy(&e, bytes.data() + header_.indexOffset, sizeof(e));
    std::vector<size_t> data;
    for (size_t i = 0; i < e.brickCount && data.size() < 2; ++i)
        if (recordOf(0, i).kind == uint8_t(BrickKind::Data)) data.push_back(i);
    ASSERT_EQ(data.size(), 2u);
    for (int j = 0; j < 2; ++j) {
        brk::BrickRecord r = recordOf(0, data[size_t(j)]);
        r.regionBlock = uint32_t(1 - j);
        std::memcpy(bytes.data() + e.brickTableOffset + data[size_t(j)] * sizeof(r), &r, sizeof(r));
    }
    resealIndex(bytes);
    writeAll(bad_, bytes);
    expectDetected("region block 1, expected 0");
}

TEST_F(Format, VerifyFindsAWrongStoredRegionBehindValidChecksums) {
    // The max of one stored region raised, the region section resealed: the file opens, only
    // verify's recomputation from the brick can see it.
    makeGoodFile();
    std::string bytes = bytes_;
    float max;
    const uint64_t at = header_.regionOffset + 4;  // level 0, first Data brick, region 0's max
    std::memcpy(&max, bytes.data() + at, sizeof max);
    max += 1.0f;
    std::memcpy(bytes.data() + at, &max, sizeof max);
    brk::FileHeader h;
    std::memcpy(&h, bytes.data(), sizeof(h));
    h.regionChecksum = XXH3_64bits(bytes.data() + h.regionOffset, h.regionSize);
    h.headerChecksum = XXH3_64bits(&h, offsetof(brk::FileHeader, headerChecksum));
    std::memcpy(bytes.data(), &h, sizeof(h));
    writeAll(bad_, bytes);
    BrkFile file(bad_);  // opens: every checksum is valid
    size_t first = 0;
    while (file.record(0, first).kind != uint8_t(BrickKind::Data)) ++first;
    glm::ivec3 b = file.layout(0).brickCoord(first);
    glm::ivec3 r = b * (file.metadata().brickSize / file.metadata().regionSize);
    std::string verify = errorOf([&] { verifyBrkFile(bad_); });
    std::string where = "region (" + std::to_string(r.x) + "," + std::to_string(r.y) + "," +
                        std::to_string(r.z) + ") of level 0 (in brick (" + std::to_string(b.x) +
                        "," + std::to_string(b.y) + "," + std::to_string(b.z) + "))";
    EXPECT_NE(verify.find(where), std::string::npos) << verify;
    EXPECT_NE(verify.find("its brick gives"), std::string::npos) << verify;
}

TEST_F(Format, VerifyFindsWrongApronsAndLevelsBehindValidChecksums) {
    makeGoodFile();
    // An apron voxel of level-0 brick (1,1,0) changed, payload and index checksums recomputed:
    // only the apron comparison can see it.
    for (auto [level, brick, voxel, what] :
         {std::tuple{0, size_t(4), size_t(0), std::string("brick (1,1,0) of level 0")},
          std::tuple{1, size_t(0), size_t(18 * 18 * 5 + 18 * 5 + 5),
                     std::string("level 1 voxel (4,4,4)")}}) {
        std::string bytes = bytes_;
        brk::BrickRecord r = recordOf(level, brick);
        ASSERT_EQ(r.codec, uint8_t(brk::Codec::None));
        bytes[r.payloadOffset + voxel] = char(bytes[r.payloadOffset + voxel] ^ 0x01);
        r.checksum = XXH3_64bits(bytes.data() + r.payloadOffset, r.storedSize);
        brk::LevelEntry e;
        std::memcpy(&e, bytes.data() + header_.indexOffset + size_t(level) * sizeof(e), sizeof(e));
        std::memcpy(bytes.data() + e.brickTableOffset + brick * sizeof(r), &r, sizeof(r));
        resealIndex(bytes);
        writeAll(bad_, bytes);
        EXPECT_NO_THROW(BrkFile(bad_).readBrickedVolume(level));  // checksums are all valid
        std::string verify = errorOf([&] { verifyBrkFile(bad_); });
        EXPECT_NE(verify.find(what), std::string::npos) << "verify said: '" << verify << "'";
    }
}

// ---- failures leave nothing behind ---------------------------------------------------------

/// Names in the test folder that look like a temporary or the output.
std::vector<std::string> leftovers(const std::string& stem) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(fs::path(outPath("x")).parent_path()))
        if (entry.path().filename().string().rfind(stem, 0) == 0)
            names.push_back(entry.path().string());
    return names;
}

class FailingSource final : public VolumeSource {
  public:
    VolumeDesc desc() const override {
        VolumeDesc d;
        d.dims = {40, 40, 100};
        return d;
    }
    void readSlab(int z0, int count, float* values, uint8_t*) override {
        if (z0 > 50)
            throw IoError("input.raw", "truncated at offset 12345 (expected 160000 bytes)");
        std::fill(values, values + 40 * 40 * count, float(z0));
    }
};

TEST_F(Format, FailuresLeaveNoFile) {
    std::string path = outPath("fail.brk");
    // A run killed while bricking here (a sanitizer halting the process) leaves its stray
    // temporary (docs/RELIABILITY.md, "Writing files"); this run must judge only its own.
    for (const std::string& stale : leftovers("fail.brk")) fs::remove(stale);
    FailingSource failing;
    EXPECT_THROW(brickVolumeToFile(failing, path), IoError);
    EXPECT_TRUE(leftovers("fail.brk").empty());

    DenseVolume v = makeVolume({20, 20, 20}, VoxelType::U8);
    DenseSource source(v);
    std::string what =
        errorOf([&] { brickVolumeToFile(source, test::outputDir() + "/no/such/dir/x.brk"); });
    EXPECT_NE(what.find("does not exist"), std::string::npos) << what;

    std::string existing = brickToFile(v, "exists.brk");
    std::string before = readAll(existing);
    DenseSource again(v);
    what = errorOf([&] { brickVolumeToFile(again, existing); });
    EXPECT_NE(what.find("exists"), std::string::npos) << what;
    EXPECT_EQ(readAll(existing), before);
    EXPECT_EQ(leftovers("exists.brk").size(), 1u);

    BrickingOptions bad;
    bad.apron = 0;
    EXPECT_THROW(brickVolumeToFile(again, outPath("badopt.brk"), bad), InputError);
    bad = {}, bad.regionSize = 6;
    EXPECT_THROW(brickVolumeToFile(again, outPath("badopt.brk"), bad), InputError);
    EXPECT_TRUE(leftovers("badopt.brk").empty());
}

// ---- bounded memory ----------------------------------------------------------------------------

/// The bound of docs/FORMAT.md for a u8 volume with X*Y planes, B=32, A=1, 4 KiB alignment.
double boundBytes(glm::ivec3 dims, int levels) {
    // docs/FORMAT.md, "Memory bound of the slab-wise writer", for u8 (s = 1), no mask, 2 threads.
    const double B = 32, E = 34, s = 1, page = 4096, MiB = 1024 * 1024;
    double total = 16 * MiB + 4 * MiB + 2 * (E * E * E * (4 + 2 * s) + 2 * MiB);
    glm::dvec2 plane(dims.x, dims.y);
    for (int k = 0; k < levels; ++k, plane = glm::ceil(plane / 2.0)) {
        double P = plane.x * plane.y, N = std::ceil(plane.x / B) * std::ceil(plane.y / B);
        total += (E + (k == 0 ? B : 0)) * P * s + 2 * MiB + 3.25 * P +
                 2 * N * std::ceil((1.01 * E * E * E * s + 64) / page) * page + N * 64;
    }
    return total;
}

TEST_F(Format, PeakMemoryDoesNotGrowWithZ) {
#ifdef BRICKRAY_SANITIZED
    GTEST_SKIP() << "sanitizer shadow memory makes RSS meaningless";
#endif
    long baseline = peakRssKiB({"--help"});  // the binary and its libraries, before any work
    std::vector<long> peaks;
    for (int z : {512, 1024}) {
        std::string spec = "gen:rock:256x256x" + std::to_string(z);
        long peak =
            peakRssKiB({"brick", "--quiet", "--no-sync", "--force", spec, outPath("mem.brk")});
        double bound = boundBytes({256, 256, z}, brkLevelCount({256, 256, z}, 32));
        std::printf("[ memory ] %s: peak %ld KiB, baseline %ld KiB, work %ld KiB, bound %.0f KiB\n",
                    spec.c_str(), peak, baseline, peak - baseline, bound / 1024);
        EXPECT_LT(double(peak - baseline) * 1024, bound) << spec;
        peaks.push_back(peak);
    }
    // Doubling Z adds a level (a few hundred KiB) but no slab of the input.
    EXPECT_LT(std::abs(peaks[1] - peaks[0]), 4 * 1024)
        << "peak grew from " << peaks[0] << " to " << peaks[1] << " KiB";
}

}  // namespace
}  // namespace brickray
