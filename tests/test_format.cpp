// Tests of the .brk format against brute force: every voxel of every level read back (level 0
// equal to the source, level k equal to the filter applied to level k-1, computed here
// independently), level-0 bricks byte-identical to the in-memory bricker, aprons and region
// min/max against dense oracles, determinism, corruption detected by the reader and by
// verify, failures that leave no file behind, and peak memory that does not grow with Z.
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <xxhash.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <tbb/global_control.h>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/generators.h>
#include <brickray/bricking/readers.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/error.h>

#include "test_util.h"

extern char** environ;

namespace brickray {
namespace {

namespace fs = std::filesystem;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A VolumeSource over a dense volume (optionally sparse: voxels equal to `background` are
/// inactive), read slab by slab like a file.
class DenseSource final : public VolumeSource {
  public:
    explicit DenseSource(const DenseVolume& v, bool sparse = false) : volume_(v), sparse_(sparse) {}
    VolumeDesc desc() const override { return volume_.desc(); }
    bool sparse() const override { return sparse_; }
    void readSlab(int z0, int count, float* values, uint8_t* active) override {
        EXPECT_EQ(z0, nextZ_) << "slabs must come in increasing z, each once";
        nextZ_ = z0 + count;
        size_t plane = size_t(volume_.dims().x) * size_t(volume_.dims().y);
        const float* from = volume_.values().data() + size_t(z0) * plane;
        std::copy(from, from + size_t(count) * plane, values);
        if (sparse_ && active)
            for (size_t i = 0; i < size_t(count) * plane; ++i) active[i] = from[i] != 0.0f;
    }

  private:
    const DenseVolume& volume_;
    bool sparse_;
    int nextZ_ = 0;
};

/// Whole numbers in the type's range with smooth parts, noise, constant slabs (so that every
/// brick kind occurs) and, for f32, fractions and a few NaN.
DenseVolume makeVolume(glm::ivec3 dims, VoxelType type, uint32_t seed = 1) {
    DenseVolume v(dims, type);
    std::mt19937 rng(seed);
    double lo = type == VoxelType::I16 ? -3000 : 0, hi = type == VoxelType::U8 ? 255 : 4000;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                double t = 0.5 + 0.5 * std::sin(0.3 * x + 0.2 * y) * std::cos(0.25 * z);
                double value = z < dims.z / 3 ? lo : lo + (hi - lo) * t + double(rng() % 7);
                float f = type == VoxelType::F32 ? float(value * 0.37)
                                                 : float(std::min(std::round(value), hi));
                if (type == VoxelType::F32 && rng() % 997 == 0) f = kNaN;
                v.at(x, y, z) = f;
            }
    v.desc().source = "test";
    return v;
}

std::string outPath(const std::string& name) {
    // One folder per test: ctest runs tests in parallel processes, and two writing the same
    // good.brk at once made each see the other's file appear.
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string dir = test::outputDir() + "/format/" + (info ? info->name() : "none");
    fs::create_directories(dir);
    std::string path = dir + "/" + name;
    fs::remove(path);
    return path;
}

std::string brickToFile(const DenseVolume& v, const std::string& name, BrickingOptions o = {},
                        bool sparse = false) {
    std::string path = outPath(name);
    o.syncToDisk = false;
    DenseSource source(v, sparse);
    brickVolumeToFile(source, path, o);
    return path;
}

bool sameBits(float a, float b) {
    return std::memcmp(&a, &b, sizeof(float)) == 0;
}

/// What the storage type holds: round half away from zero, clamp, NaN -> 0 (f32 unchanged).
float stored(VoxelType type, float v) {
    if (type == VoxelType::F32) return v;
    double lo = type == VoxelType::I16 ? -32768 : 0, hi = type == VoxelType::U8    ? 255
                                                          : type == VoxelType::U16 ? 65535
                                                                                   : 32767;
    return std::isnan(v) ? 0.0f
                         : float(std::clamp(std::round(double(v)), lo, hi)) + 0.0f;  // -0 -> +0
}

/// The stated filter, brute force: the 2x2x2 block cropped to the volume, NaN ignored; the
/// mean summed in double in z, y, x order.
DenseVolume downsample(const DenseVolume& fine, brk::LodFilter filter) {
    glm::ivec3 d = (fine.dims() + 1) / 2;
    DenseVolume coarse(d, fine.desc().type);
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                double sum = 0;
                float mx = kNaN;
                int n = 0;
                for (int fz = 2 * z; fz < std::min(2 * z + 2, fine.dims().z); ++fz)
                    for (int fy = 2 * y; fy < std::min(2 * y + 2, fine.dims().y); ++fy)
                        for (int fx = 2 * x; fx < std::min(2 * x + 2, fine.dims().x); ++fx) {
                            float v = fine.at(fx, fy, fz);
                            if (std::isnan(v)) continue;
                            sum += v, mx = n == 0 ? v : std::max(mx, v), ++n;
                        }
                float v = n == 0 ? kNaN : filter == brk::LodFilter::Max ? mx : float(sum / n);
                coarse.at(x, y, z) = stored(fine.desc().type, v);
            }
    return coarse;
}

void expectSameVoxels(const DenseVolume& expected, const DenseVolume& actual,
                      const std::string& what) {
    ASSERT_EQ(expected.dims(), actual.dims()) << what;
    for (size_t i = 0; i < expected.values().size(); ++i)
        ASSERT_TRUE(sameBits(expected.values()[i], actual.values()[i]))
            << what << ": voxel " << i << " expected " << expected.values()[i] << " got "
            << actual.values()[i];
}

/// Level 0 equal to the source, each level k the filter of level k-1 as read back.
void expectLevelsRoundTrip(const DenseVolume& source, const std::string& path,
                           brk::LodFilter filter) {
    BrkFile file(path);
    DenseVolume previous = file.readDense(0);
    DenseVolume quantized = source;
    for (float& v : quantized.values()) v = stored(source.desc().type, v);
    expectSameVoxels(quantized, previous, path + " level 0");
    for (int k = 1; k < file.levelCount(); ++k) {
        DenseVolume level = file.readDense(k);
        expectSameVoxels(downsample(previous, filter), level, path + " level " + std::to_string(k));
        previous = std::move(level);
    }
    EXPECT_TRUE(
        glm::all(glm::lessThanEqual(previous.dims(), glm::ivec3(file.metadata().brickSize))));
}

std::string readAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

void writeAll(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

class Format : public ::testing::Test {
  protected:
    /// A small u8 file without compression (so that tests can edit payload bytes).
    void makeGoodFile() {
        DenseVolume v = makeVolume({45, 37, 29}, VoxelType::U8, 11);
        BrickingOptions o;
        o.brickSize = 16, o.codec = brk::Codec::None;
        good_ = brickToFile(v, "good.brk", o);
        bytes_ = readAll(good_);
        bad_ = outPath("bad.brk");
        std::memcpy(&header_, bytes_.data(), sizeof(header_));
    }
    /// The reader fails at open or at the first brick read; verify fails too; both say `what`.
    void expectDetected(const std::string& what) {
        std::string reader = errorOf([&] {
            BrkFile file(bad_);
            for (int k = 0; k < file.levelCount(); ++k) file.readBrickedVolume(k);
        });
        EXPECT_NE(reader.find(what), std::string::npos) << "reader said: '" << reader << "'";
        EXPECT_NE(reader.find(bad_), std::string::npos) << reader;
        std::string verify = errorOf([&] { verifyBrkFile(bad_); });
        EXPECT_NE(verify.find(what), std::string::npos) << "verify said: '" << verify << "'";
    }
    /// Rewrites the brick table checksum chain so that only a semantic check can notice.
    void resealIndex(std::string& bytes) {
        brk::FileHeader h;
        std::memcpy(&h, bytes.data(), sizeof(h));
        h.indexChecksum = XXH3_64bits(bytes.data() + h.indexOffset, h.indexSize);
        h.headerChecksum = XXH3_64bits(&h, offsetof(brk::FileHeader, headerChecksum));
        std::memcpy(bytes.data(), &h, sizeof(h));
    }
    brk::BrickRecord recordOf(int level, size_t brick) {
        brk::LevelEntry e;
        std::memcpy(&e, bytes_.data() + header_.indexOffset + size_t(level) * sizeof(e), sizeof(e));
        brk::BrickRecord r;
        std::memcpy(&r, bytes_.data() + e.brickTableOffset + brick * sizeof(r), sizeof(r));
        return r;
    }
    std::string good_, bad_, bytes_;
    brk::FileHeader header_{};
};

TEST_F(Format, RoundTripEveryTypeAndCodec) {
    for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::I16, VoxelType::F32})
        for (brk::Codec codec : {brk::Codec::None, brk::Codec::Lz4, brk::Codec::Zstd}) {
            SCOPED_TRACE(std::string(voxelTypeName(type)) + " " +
                         std::string(brk::codecName(codec)));
            DenseVolume v = makeVolume({45, 37, 29}, type);
            BrickingOptions o;
            o.brickSize = 16, o.codec = codec;
            o.lodFilter = codec == brk::Codec::Lz4 ? brk::LodFilter::Mean : brk::LodFilter::Max;
            std::string path = brickToFile(v, "rt.brk", o);
            EXPECT_EQ(BrkFile(path).levelCount(), 3);  // 45 -> 23 -> 12
            expectLevelsRoundTrip(v, path, *o.lodFilter);
        }
}

TEST_F(Format, RoundTripThinAndTinyVolumes) {
    for (glm::ivec3 dims :
         {glm::ivec3(1, 40, 33), glm::ivec3(50, 1, 1), glm::ivec3(19, 23, 1), glm::ivec3(1)})
        for (brk::LodFilter filter : {brk::LodFilter::Max, brk::LodFilter::Mean}) {
            SCOPED_TRACE(std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                         std::to_string(dims.z));
            DenseVolume v = makeVolume(dims, VoxelType::U16, 3);
            BrickingOptions o;
            o.brickSize = 8, o.lodFilter = filter;
            std::string path = brickToFile(v, "thin.brk", o);
            expectLevelsRoundTrip(v, path, filter);
            EXPECT_NO_THROW(verifyBrkFile(path));
        }
}

TEST_F(Format, Level0BricksEqualTheInMemoryBricker) {
    for (auto [brickSize, apron] : {std::pair{16, 1}, std::pair{32, 2}, std::pair{8, 3}}) {
        DenseVolume v = makeVolume({45, 37, 29}, VoxelType::I16, 5);
        BrickingOptions o;
        o.brickSize = brickSize, o.apron = apron, o.regionSize = std::min(8, brickSize);
        BrickedVolume expected = brickVolume(v, brickSize, apron);
        BrickedVolume actual = BrkFile(brickToFile(v, "same.brk", o)).readBrickedVolume(0);
        ASSERT_EQ(expected.bricks.size(), actual.bricks.size());
        for (size_t i = 0; i < expected.bricks.size(); ++i) {
            EXPECT_EQ(expected.bricks[i].kind, actual.bricks[i].kind) << "brick " << i;
            EXPECT_EQ(expected.bricks[i].payload, actual.bricks[i].payload) << "brick " << i;
            EXPECT_TRUE(sameBits(expected.bricks[i].constant, actual.bricks[i].constant));
        }
    }
}

TEST_F(Format, ApronsAndRegionsMatchBruteForce) {
    DenseVolume v = makeVolume({45, 37, 29}, VoxelType::F32, 7);
    BrickingOptions o;
    o.brickSize = 16, o.regionSize = 4, o.apron = 2;
    BrkFile file(brickToFile(v, "regions.brk", o));
    for (int k = 0; k < file.levelCount(); ++k) {
        DenseVolume dense = file.readDense(k);
        RegionGrid expected = computeRegionMinMaxDense(dense, 4), actual = file.regionGrid(k);
        ASSERT_EQ(expected.dims, actual.dims);
        for (size_t i = 0; i < expected.minMax.size(); ++i)
            ASSERT_EQ(expected.minMax[i], actual.minMax[i]) << "level " << k << " region " << i;
        const BrickLayout& layout = file.layout(k);
        for (size_t b = 0; b < layout.brickCount(); ++b) {
            Brick brick = file.readBrick(k, b);
            glm::ivec3 start = layout.brickOrigin(layout.brickCoord(b)) - layout.apron;
            int e = layout.storedEdge();
            for (int i = 0; i < e * e * e; ++i) {
                glm::ivec3 s(i % e, i / e % e, i / (e * e));
                float got = brick.kind == BrickKind::Data
                                ? decodeVoxel(VoxelType::F32, brick.payload.data(), size_t(i))
                                : brick.constant;
                ASSERT_TRUE(sameBits(dense.clampedAt(start + s), got))
                    << "level " << k << " brick " << b;
            }
        }
    }
}

// The writer keeps voxels in their storage type (integer min/max, sums in integers); the
// dense oracle works in float. Every type, both filters, a brick size the dims do not divide.
TEST_F(Format, NativeTypedRegionsEqualBruteForceForEveryType) {
    for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::I16, VoxelType::F32})
        for (brk::LodFilter filter : {brk::LodFilter::Max, brk::LodFilter::Mean}) {
            SCOPED_TRACE(std::string(voxelTypeName(type)) + " " +
                         std::string(brk::lodFilterName(filter)));
            DenseVolume v = makeVolume({45, 37, 29}, type, 13);
            BrickingOptions o;
            o.brickSize = 16, o.regionSize = 4, o.lodFilter = filter, o.codec = brk::Codec::None;
            std::string path = brickToFile(v, "native.brk", o);
            expectLevelsRoundTrip(v, path, filter);
            BrkFile file(path);
            for (int k = 0; k < file.levelCount(); ++k) {
                RegionGrid expected = computeRegionMinMaxDense(file.readDense(k), 4);
                const RegionGrid& actual = file.regionGrid(k);
                ASSERT_EQ(expected.dims, actual.dims);
                for (size_t i = 0; i < expected.minMax.size(); ++i)
                    ASSERT_TRUE(sameBits(expected.minMax[i].x, actual.minMax[i].x) &&
                                sameBits(expected.minMax[i].y, actual.minMax[i].y))
                        << "level " << k << " region " << i;
            }
        }
}

// Raw files are read straight into the storage type (no float detour): the same bytes as the
// float path, in either byte order.
TEST_F(Format, RawFilesReadNativelyGiveTheFloatPathsBytes) {
    for (VoxelType type : {VoxelType::U8, VoxelType::U16, VoxelType::I16, VoxelType::F32})
        for (bool big : {false, true}) {
            SCOPED_TRACE(std::string(voxelTypeName(type)) + (big ? " big" : " little"));
            DenseVolume v = makeVolume({45, 37, 29}, type, 17);
            std::vector<uint8_t> bytes(v.values().size() * voxelTypeSize(type));
            encodeVoxels(type, v.values().data(), v.values().size(), bytes.data());
            size_t size = voxelTypeSize(type);
            if (big)
                for (size_t i = 0; i < bytes.size(); i += size)
                    std::reverse(bytes.begin() + long(i), bytes.begin() + long(i + size));
            std::string raw = outPath("volume.raw");
            std::ofstream(raw, std::ios::binary)
                .write(reinterpret_cast<const char*>(bytes.data()), long(bytes.size()));
            ReaderOptions ro;
            ro.format = "raw", ro.dims = v.dims(), ro.type = std::string(voxelTypeName(type));
            ro.endian = big ? "big" : "little";
            std::unique_ptr<VolumeSource> source = openVolumeSource(raw, ro);
            BrickingOptions o;
            o.brickSize = 16, o.codec = brk::Codec::Zstd, o.syncToDisk = false;
            std::string fromFile = outPath("native_raw.brk");
            brickVolumeToFile(*source, fromFile, o);
            // The float path, with the source description the raw reader gives.
            v.desc().source = source->desc().source;
            std::string fromFloats = brickToFile(v, "float_path.brk", o);
            EXPECT_TRUE(readAll(fromFile) == readAll(fromFloats));
        }
}

TEST_F(Format, SameBytesWhateverTheThreads) {
    DenseVolume v = makeVolume({70, 45, 61}, VoxelType::U8, 9);
    BrickingOptions o;
    o.brickSize = 16;
    std::string a, b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = brickToFile(v, "threads1.brk", o);
    }
    b = brickToFile(v, "threads2.brk", o);
    std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
    std::string ba((std::istreambuf_iterator<char>(fa)), {}),
        bb((std::istreambuf_iterator<char>(fb)), {});
    EXPECT_EQ(ba.size(), bb.size());
    EXPECT_TRUE(ba == bb);
}

TEST_F(Format, ConstantEmptyAndHistogram) {
    DenseVolume v(glm::ivec3(40, 40, 40), VoxelType::U8);
    for (int z = 20; z < 40; ++z)
        for (int y = 0; y < 40; ++y)
            for (int x = 0; x < 40; ++x)
                v.at(x, y, z) = x < 10 ? 0.0f : float((x * 7 + y * 3 + z) % 200 + 1);
    BrickingOptions o;
    o.brickSize = 8;
    BrkFile file(brickToFile(v, "sparse.brk", o, /*sparse=*/true));
    EXPECT_TRUE(file.metadata().sparse);
    const BrkLevelInfo& level0 = file.metadata().levels[0];
    EXPECT_GT(level0.emptyBricks, 0u);
    EXPECT_GT(level0.dataBricks, 0u);
    EXPECT_EQ(level0.emptyBricks + level0.constantBricks + level0.dataBricks, 125u);
    // Regions of empty bricks hold their value (the background, 0 here), so that a transfer
    // function that makes the background visible draws them; the file records the background.
    EXPECT_EQ(file.regionGrid(0).minMax[0], glm::vec2(0.0f, 0.0f));
    EXPECT_EQ(file.metadata().background, 0.0);
    EXPECT_FALSE(file.metadata().levelSet);
    EXPECT_EQ(file.metadata().lodFilter, brk::LodFilter::Max);  // auto: not a level set
    // Histogram: every stored level-0 voxel outside Empty bricks, exact for u8.
    const BrkHistogram& h = file.metadata().histogram;
    std::vector<uint64_t> expected(256, 0);
    BrickedVolume bricks = file.readBrickedVolume(0);
    for (int z = 0; z < 40; ++z)
        for (int y = 0; y < 40; ++y)
            for (int x = 0; x < 40; ++x) {
                if (bricks.bricks[bricks.layout.brickIndex(glm::ivec3(x, y, z) / 8)].kind ==
                    BrickKind::Empty)
                    continue;
                double w = (h.max - h.min) / 256.0;
                expected[size_t(std::min(255.0, std::floor((v.at(x, y, z) - h.min) / w)))]++;
            }
    EXPECT_EQ(h.min, 0.0);
    EXPECT_EQ(h.max, 200.0);
    EXPECT_EQ(h.counts, expected);
    EXPECT_NO_THROW(verifyBrkFile(file.path()));
}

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

TEST_F(Format, VersionOneFilesAreRefusedWithWhatToDo) {
    // Version 1 drew Empty bricks transparent and recorded no background: a reader of version 2
    // must not draw such a file as if its Empty bricks held their value.
    makeGoodFile();
    std::string bytes = bytes_;
    uint32_t one = 1;
    std::memcpy(bytes.data() + offsetof(brk::FileHeader, version), &one, sizeof one);
    writeAll(bad_, bytes);
    expectDetected("format version 1");
    expectDetected("brick the source again");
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

/// Peak RSS in KiB of the brickray binary run with `args` (from wait4's rusage of the child).
long peakRssKiB(std::vector<std::string> args) {
    args.insert(args.begin(), BRICKRAY_EXE);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t quiet;  // the child's stdout (help text, summary) is not ours
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    EXPECT_EQ(posix_spawn(&pid, BRICKRAY_EXE, &quiet, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&quiet);
    int status = 0;
    struct rusage usage {};
    EXPECT_EQ(wait4(pid, &status, 0, &usage), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << args[1] << " failed";
    return usage.ru_maxrss;
}

/// The bound of docs/FORMAT.md for a u8 volume with X*Y planes, B=32, A=1, 4 KiB alignment.
double boundBytes(glm::ivec3 dims, int levels) {
    // docs/FORMAT.md, "Memory bound of the streamed writer", for u8 (s = 1), no mask, 2 threads.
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
