// The value range and histograms of a .brk file count Empty bricks at their value (issue 12:
// "Empty means the background value"). A sparse volume whose background lies outside its active
// values has the same range as the same volume read densely, so a transfer function spans the
// same domain whether the .vdb or its .brk is rendered, and the viewer's histogram and iso
// slider reach the background.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/viewer/view_volume.h>

#include "test_util.h"
#include "vdb_test_grids.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

constexpr float kBackground = 7.0f;
constexpr int kBrick = 16;

/// Two fully active cubes of one brick each, values in [1, 2), at opposite corners of a 64^3
/// box: every other brick of the box holds only inactive background, so it is Empty, and no
/// Data brick's interior holds the background.
std::string twoCubes() {
    test::VdbGrid grid{"two_cubes", test::VdbType::Float, kBackground, 1.0, {}};
    for (int corner : {0, 48})
        for (int z = 0; z < kBrick; ++z)
            for (int y = 0; y < kBrick; ++y)
                for (int x = 0; x < kBrick; ++x)
                    grid.on(glm::ivec3(corner) + glm::ivec3(x, y, z),
                            1.0f + float(x + 2 * y + 3 * z) / 128.0f);
    std::string dir = test::outputDir() + "/value_range";
    fs::create_directories(dir);
    std::string path = dir + "/two_cubes.vdb";
    test::writeVdb(path, {grid});
    return path;
}

std::string brick(const std::string& vdb, bool slabPath) {
    BrickingOptions o;
    o.brickSize = kBrick, o.overwrite = true, o.syncToDisk = false, o.slabPath = slabPath;
    std::string out = vdb + (slabPath ? ".slab.brk" : ".tiled.brk");
    brickVolumeToFile(*openVolumeSource(vdb), out, o);
    return out;
}

constexpr uint64_t kBackgroundVoxels = (64ull * 64 * 64) - 2ull * kBrick * kBrick * kBrick;

TEST(ValueRange, EmptyBricksCountAtTheBackgroundValue) {
    std::string vdb = twoCubes();
    DenseVolume dense = readWholeVolume(vdb);
    ASSERT_EQ(dense.desc().valueMax, kBackground);  // the dense read holds the background
    for (bool slabPath : {false, true}) {
        SCOPED_TRACE(slabPath ? "slab path" : "tiled path");
        BrkFile file(brick(vdb, slabPath));
        const BrkMetadata& m = file.metadata();
        ASSERT_GT(m.levels[0].emptyBricks, 0u);
        EXPECT_EQ(m.background, double(kBackground));
        // The oracle: the same volume read densely.
        EXPECT_EQ(m.desc.valueMin, dense.desc().valueMin);
        EXPECT_EQ(m.desc.valueMax, dense.desc().valueMax);
        EXPECT_EQ(m.histogram.min, dense.desc().valueMin);
        EXPECT_EQ(m.histogram.max, double(kBackground));
        uint64_t total = 0;
        for (uint64_t c : m.histogram.counts) total += c;
        EXPECT_EQ(total, 64ull * 64 * 64);
        // The background is the top of the range: the last bin holds exactly its voxels.
        EXPECT_EQ(m.histogram.counts.back(), kBackgroundVoxels);
    }
}

TEST(ValueRange, TheViewersHistogramCountsEmptyBricks) {
    BrkFile file(brick(twoCubes(), false));
    BrickedVolume level0 = file.readBrickedVolume(0);
    viewer::VolumeHistograms h = viewer::computeHistograms(level0);
    uint64_t total = 0;
    for (uint64_t c : h.values) total += c;
    EXPECT_EQ(total, 64ull * 64 * 64);  // 64^3 voxels: no subsampling
    EXPECT_EQ(h.values.back(), kBackgroundVoxels);
}

}  // namespace
}  // namespace brickray
