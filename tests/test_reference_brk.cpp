// The CPU oracle of a .brk file (BrkLevelVoxels): it reads the file brick by brick, holds only
// the bricks its rays reach, and gives the images the oracle of the same voxels held densely
// gives, bit for bit.
#include <cstring>

#include <brickray/bricking/readers.h>
#include <brickray/raycast/reference_renderer.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

// The oracle of an out-of-core view reads the .brk file brick by brick: every image it makes must
// be bit-identical to the oracle of the same voxels held densely, at level 0 and at a coarser
// level, in every mode and both interpolations; dims 45 are not a multiple of B = 16, so the
// partial bricks' aprons at the far border are read too.
TEST(ReferenceFromBrk, BitIdenticalToTheDenseOracle) {
    for (const char* spec : {"gen:shell:45", "gen:vessels:45"}) {
        std::string path = test::brickedFile(spec, 16, std::string("oracle_") + (spec + 4));
        BrkFile file(path);
        for (int level : {0, 1}) {
            DenseVolume dense = level == 0 ? readWholeVolume(spec) : file.readDense(level);
            // The file records the stored voxels' range (the generator its nominal one), and the
            // transfer function maps that range: the voxels are what is compared.
            dense.desc().valueMin = file.desc(level).valueMin;
            dense.desc().valueMax = file.desc(level).valueMax;
            BrkLevelVoxels bricks(file, level);
            for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip})
                for (Interpolation interp : {Interpolation::Linear, Interpolation::Nearest}) {
                    RenderSettings s = test::rampSettings(interp, 48);
                    s.mode = mode;
                    s.isoValue = float(dense.desc().valueMin +
                                       0.25 * (dense.desc().valueMax - dense.desc().valueMin));
                    for (double azimuth : {30.0, 180.0}) {
                        Camera camera = Camera::orbit(dense.desc(), azimuth, 25.0, 1.8);
                        std::vector<float> depthA, depthB;
                        Image a = renderReference(dense, camera, s, {}, nullptr, &depthA);
                        Image b = renderReference(bricks, camera, s, {}, nullptr, &depthB);
                        SCOPED_TRACE(std::string(spec) + " level " + std::to_string(level) +
                                     " mode " + std::to_string(int(mode)) + " interp " +
                                     std::to_string(int(interp)));
                        ASSERT_GT(test::coverage(a), 0.005);  // the view shows the volume
                        ASSERT_EQ(0, std::memcmp(a.pixels.data(), b.pixels.data(),
                                                 a.pixels.size() * sizeof(a.pixels[0])));
                        ASSERT_EQ(0, std::memcmp(depthA.data(), depthB.data(),
                                                 depthA.size() * sizeof(float)));
                    }
                }
        }
    }
}

// It holds only the bricks the rays reach: one ray through the middle reads a column of them.
TEST(ReferenceFromBrk, ReadsOnlyTheBricksTheRaysReach) {
    BrkFile file(test::brickedFile("gen:shell:64", 16, "oracle_shell64"));
    BrkLevelVoxels bricks(file, 0);
    RenderSettings s = test::rampSettings(Interpolation::Linear, 1);
    renderReference(bricks, Camera::orbit(file.desc(0), 0.0, 0.0, 2.0), s);
    uint64_t dataBricks = file.metadata().levels[0].dataBricks;
    EXPECT_GT(bricks.bricksRead(), 0u);
    EXPECT_LE(bricks.bricksRead(), 4u * 4u);  // a 1-pixel ray crosses at most a 2x2 column of 4
    EXPECT_LT(bricks.bricksRead(), dataBricks);
    EXPECT_EQ(bricks.bytesHeld(), bricks.bricksRead() * file.layout(0).storedVoxels() *
                                      voxelTypeSize(file.desc(0).type));
}

}  // namespace
}  // namespace brickray
