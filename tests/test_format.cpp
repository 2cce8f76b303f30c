// Tests of the .brk format against brute force: every voxel of every level read back (level 0
// equal to the source, level k equal to the filter applied to level k-1, computed here
// independently), level-0 bricks byte-identical to the in-memory bricker, aprons and region
// min/max against dense oracles, native-type reading, determinism, brick kinds and the
// histogram; the stored-brick formulas of BrickLayout. Corruption, failures and memory are in
// test_format_faults.cpp.
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include <tbb/global_control.h>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/readers.h>
#include <brickray/bricking/region_minmax.h>

#include "format_test_util.h"

namespace brickray {
namespace {

using test::brickToFile;
using test::Format;
using test::kNaN;
using test::makeVolume;
using test::outPath;
using test::readAll;
using test::sameBits;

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

// The stored-brick formulas of BrickLayout against counting: stored voxels in x-fastest
// order, interior voxels after A apron voxels per axis, interiors clipped at the border.
TEST(BrickLayoutFormulas, StoredIndexAndInteriorSizeAgreeWithBruteForce) {
    BrickLayout layout({45, 37, 29}, 16, 2);
    const int e = layout.storedEdge();
    size_t i = 0;
    for (int z = 0; z < e; ++z)
        for (int y = 0; y < e; ++y)
            for (int x = 0; x < e; ++x, ++i) {
                ASSERT_EQ(layout.storedIndex({x, y, z}), i);
                ASSERT_EQ(layout.storedCoord(i), glm::ivec3(x, y, z));
                if (x >= 2 && y >= 2 && z >= 2) {
                    ASSERT_EQ(layout.interiorIndex({x - 2, y - 2, z - 2}), i);
                }
            }
    for (size_t b = 0; b < layout.brickCount(); ++b) {
        glm::ivec3 c = layout.brickCoord(b), inside(0);
        for (int a = 0; a < 3; ++a)
            for (int v = c[a] * 16; v < c[a] * 16 + 16; ++v) inside[a] += v < layout.volumeDims[a];
        EXPECT_EQ(layout.interiorSize(c), inside) << "brick " << b;
        EXPECT_EQ(layout.storedOrigin(c), c * 16 - 2);
    }
}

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
        RegionGrid expected = computeRegionMinMaxDense(dense, 4), actual = file.regionGrid(k, 4);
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
                RegionGrid actual = file.regionGrid(k, 4);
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
    EXPECT_EQ(file.regionGrid(0, o.regionSize).minMax[0], glm::vec2(0.0f, 0.0f));
    EXPECT_EQ(file.metadata().background, 0.0);
    EXPECT_FALSE(file.metadata().levelSet);
    EXPECT_EQ(file.metadata().lodFilter, brk::LodFilter::Max);  // auto: not a level set
    // Histogram: every level-0 voxel, those of Empty bricks at their value (the background),
    // exact for u8: the dense volume's histogram.
    const BrkHistogram& h = file.metadata().histogram;
    std::vector<uint64_t> expected(256, 0);
    for (int z = 0; z < 40; ++z)
        for (int y = 0; y < 40; ++y)
            for (int x = 0; x < 40; ++x) {
                double w = (h.max - h.min) / 256.0;
                expected[size_t(std::min(255.0, std::floor((v.at(x, y, z) - h.min) / w)))]++;
            }
    EXPECT_EQ(h.min, 0.0);
    EXPECT_EQ(h.max, 200.0);
    EXPECT_EQ(h.counts, expected);
    EXPECT_NO_THROW(verifyBrkFile(file.path()));
}

}  // namespace
}  // namespace brickray
