// The tiled bricking path of sparse (OpenVDB) sources against the slab path: for every input
// and option set, the two .brk files must be equal byte for byte (header, index, records,
// region grids, payloads, checksums, metadata). Inputs are made with OpenVDB here: level sets,
// fog volumes with active tiles, int32 and double grids, NaN and -0 voxels, VDB tiles of
// different values meeting inside one window tile.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>

#include "brk_slabs.h"
#include "brk_tiles.h"
#include "test_util.h"
#include "vdb_test_grids.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

std::string dir() {
    std::string d = test::outputDir() + "/sparse_bricking";
    fs::create_directories(d);
    return d;
}

std::vector<char> bytesOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string writeVdb(const std::string& name, test::VdbGrid grid) {
    grid.name = name;
    std::string path = dir() + "/" + name + ".vdb";
    test::writeVdb(path, {grid});
    return path;
}

/// Bricks `vdb` through both paths; expects equal bytes and returns the brick kinds counted.
BrkLevelInfo expectSameBytes(const std::string& vdb, BrickingOptions o) {
    o.overwrite = true, o.syncToDisk = false;
    std::string tiled = vdb + ".tiled.brk", slab = vdb + ".slab.brk";
    auto source = openVolumeSource(vdb);
    o.slabPath = false;
    brickVolumeToFile(*source, tiled, o);
    source = openVolumeSource(vdb);
    o.slabPath = true;
    brickVolumeToFile(*source, slab, o);
    std::vector<char> a = bytesOf(tiled), b = bytesOf(slab);
    EXPECT_GT(a.size(), 0u);
    EXPECT_TRUE(a == b) << vdb << ": tiled " << a.size() << " bytes, slab " << b.size();
    BrkLevelInfo sum;
    BrkFile file(tiled);
    for (const BrkLevelInfo& level : file.metadata().levels) {
        sum.dataBricks += level.dataBricks, sum.emptyBricks += level.emptyBricks;
        sum.constantBricks += level.constantBricks;
    }
    return sum;
}

/// A narrow-band dodecahedron written as NAME.vdb.
std::string dodecahedron(const std::string& name, float scale, float halfWidth) {
    std::string path = dir() + "/" + name + ".vdb";
    test::writePlatonicLevelSet(path, name, 12, scale, {-9.3f, -31.1f, 4.7f}, 1.0f, halfWidth);
    return path;
}

TEST(SparseBricking, LevelSetOptionSweep) {
    std::string vdb = dodecahedron("dodeca_w3", 37.0f, 3.0f);
    struct Case {
        int brickSize, apron;
        brk::Codec codec;
        brk::LodFilter filter;
    };
    for (Case c : {Case{8, 1, brk::Codec::None, brk::LodFilter::Mean},
                   Case{8, 3, brk::Codec::Lz4, brk::LodFilter::Max},
                   Case{16, 2, brk::Codec::Zstd, brk::LodFilter::Mean},
                   Case{16, 4, brk::Codec::None, brk::LodFilter::Max},
                   Case{32, 1, brk::Codec::Zstd, brk::LodFilter::Max},
                   Case{32, 4, brk::Codec::Lz4, brk::LodFilter::Mean}}) {
        SCOPED_TRACE(std::to_string(c.brickSize) + "/" + std::to_string(c.apron));
        BrickingOptions o;
        o.brickSize = c.brickSize, o.apron = c.apron, o.codec = c.codec, o.lodFilter = c.filter;
        o.regionSize = std::min(8, c.brickSize);
        BrkLevelInfo kinds = expectSameBytes(vdb, o);
        // Not trivially equal: data bricks, and Empty ones (inside and outside) where bricks
        // are small enough to miss the band.
        EXPECT_GT(kinds.dataBricks, 0u);
        if (c.brickSize < 32) {
            EXPECT_GT(kinds.emptyBricks, 0u);
        }
    }
}

TEST(SparseBricking, NarrowBandOfOneVoxel) {
    BrickingOptions o;
    o.brickSize = 16;
    EXPECT_GT(expectSameBytes(dodecahedron("dodeca_w1", 29.0f, 1.0f), o).dataBricks, 0u);
}

/// Active tiles of two values, leaves with values that vary, NaN and -0 voxels.
test::VdbGrid fog() {
    test::VdbGrid grid;
    grid.tile(1, {-16, 0, 0}, 0.5, true);  // 8^3 tiles side by side
    grid.tile(1, {-8, 0, 0}, 0.75, true);
    grid.tile(1, {0, 0, 0}, 0.5, false);
    grid.tile(2, {128, 0, 0}, 2.0, true);  // a 128^3 tile
    for (int i = 0; i < 400; ++i)
        grid.on({(i * 37) % 150 - 20, (i * 11) % 40, (i * 7) % 30}, std::sin(float(i)));
    grid.on({3, 3, 3}, std::numeric_limits<float>::quiet_NaN());
    grid.on({4, 3, 3}, -0.0);
    grid.off({5, 3, 3}, -0.0);
    grid.on({140, 5, 5}, -0.0);
    return grid;
}

TEST(SparseBricking, FogWithTilesNanAndNegativeZero) {
    std::string vdb = writeVdb("fog", fog());
    for (brk::LodFilter filter : {brk::LodFilter::Mean, brk::LodFilter::Max})
        for (int apron : {1, 2}) {
            BrickingOptions o;
            o.brickSize = 16, o.apron = apron, o.lodFilter = filter;
            BrkLevelInfo kinds = expectSameBytes(vdb, o);
            EXPECT_GT(kinds.constantBricks, 0u);
            EXPECT_GT(kinds.dataBricks, 0u);
        }
}

/// Tiles of different values meeting inside one window tile (the box starts off the VDB
/// node grid, so window tiles straddle VDB tiles), and a uniform -0 region.
TEST(SparseBricking, TilesOfDifferentValuesInOneWindowTile) {
    test::VdbGrid grid{"", test::VdbType::Float, 1.0, 1.0, {}};
    grid.on({-5, -3, -2}, 7.0);  // the box starts here
    for (int x = 0; x < 6; ++x)
        for (int z = 0; z < 3; ++z)
            grid.tile(1, {8 * x, 0, 8 * z}, x % 3 == 0 ? -0.0 : double(x % 2), x != 4);
    grid.tile(1, {0, 8, 0}, -1.0, false);  // inactive, not the background
    grid.on({60, 20, 30}, 3.0);
    BrickingOptions o;
    o.brickSize = 8, o.apron = 1;
    expectSameBytes(writeVdb("tiles_meet", grid), o);
    o.brickSize = 16, o.apron = 3, o.lodFilter = brk::LodFilter::Max;
    expectSameBytes(writeVdb("tiles_meet", grid), o);
}

/// Large uniform regions of -0 and of a NaN with a payload: the coarse levels turn them into
/// +0 (mean) and the canonical NaN, which the shortcut for uniform coarse tiles must give too.
TEST(SparseBricking, UniformNegativeZeroAndNanRegions) {
    uint32_t bits = 0x7fc01234u;  // a quiet NaN with a payload
    float nan;
    std::memcpy(&nan, &bits, sizeof(nan));
    test::VdbGrid grid;
    grid.tile(2, {0, 0, 0}, -0.0, true);
    grid.tile(2, {128, 0, 0}, nan, true);
    grid.on({100, 60, 70}, 5.0).on({3, 130, 2}, 1.0);
    std::string vdb = writeVdb("zero_nan", grid);
    for (brk::LodFilter filter : {brk::LodFilter::Mean, brk::LodFilter::Max}) {
        BrickingOptions o;
        o.brickSize = 16, o.lodFilter = filter;
        EXPECT_GT(expectSameBytes(vdb, o).constantBricks, 0u);
    }
}

TEST(SparseBricking, Int32AndDoubleGrids) {
    test::VdbGrid ints{"", test::VdbType::Int32, -3.0, 1.0, {}};
    test::VdbGrid doubles{"", test::VdbType::Double, 0.25, 1.0, {}};
    ints.tile(1, {8, 8, 8}, 9, true);
    doubles.tile(1, {8, 8, 8}, 1.0 + 1e-12, true);
    doubles.tile(1, {16, 8, 8}, 1.0, true);  // the same as a float
    for (int i = 0; i < 300; ++i) {
        glm::ivec3 c((i * 13) % 50, (i * 7) % 33, (i * 3) % 41);
        ints.on(c, i - 150);
        doubles.on(c, 1.0 / (i + 1));
    }
    BrickingOptions o;
    o.brickSize = 8;
    expectSameBytes(writeVdb("ints", ints), o);
    expectSameBytes(writeVdb("doubles", doubles), o);
}

TEST(SparseBricking, BoxSmallerThanOneBrick) {
    test::VdbGrid grid{"", test::VdbType::Float, 2.0, 1.0, {}};
    grid.on({-1, 2, 3}, 1.0).on({3, 6, 4}, -1.0);
    BrickingOptions o;
    o.brickSize = 16, o.apron = 2;
    expectSameBytes(writeVdb("small", grid), o);
}

/// The shortcut for uniform coarse tiles against the dense Downsampler: a uniform volume of
/// odd dims (blocks of 8, 4, 2 and 1 voxels) downsampled densely gives filterUniform()'s value.
TEST(SparseBricking, UniformCoarseValueIsTheDenseDownsamplersValue) {
    const float nan = std::numeric_limits<float>::quiet_NaN(),
                inf = std::numeric_limits<float>::infinity();
    for (brk::LodFilter filter : {brk::LodFilter::Mean, brk::LodFilter::Max})
        for (float v : {1.5f, -0.0f, 0.0f, nan, -nan, inf, -inf, 1e-40f, 3.4e38f, -7.25f}) {
            const glm::ivec3 dims(3, 3, 3);
            brk::Downsampler<float> down(dims, filter, VoxelType::F32, true);
            std::vector<float> plane(9, v);
            std::vector<uint8_t> mask(9, 1);
            for (int z = 0; z < 3; ++z) {
                if (!down.push(z, plane.data(), mask.data())) continue;
                for (int i = 0; i < 4; ++i) {
                    float dense = down.coarse()[i];
                    int n = (z == 1 ? 2 : 1) * (i % 2 == 0 ? 2 : 1) * (i / 2 == 0 ? 2 : 1);
                    float shortcut = brk::filterUniform(v, n, filter);
                    EXPECT_EQ(std::memcmp(&dense, &shortcut, 4), 0)
                        << v << " n " << n << ": " << dense << " vs " << shortcut;
                }
            }
        }
}

}  // namespace
}  // namespace brickray
