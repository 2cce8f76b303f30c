// The real MRI that scripts/fetch_data.sh fetches, end to end: bricked into a .brk file, verified,
// read back, and rendered on the GPU with skipping against the CPU reference of the same voxels.
// Skipped (with a message) when scripts/fetch_data.sh has not filled the data cache.
#include <cstdlib>
#include <filesystem>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>

#include "test_util.h"

namespace brickray {
namespace {

using test::GlTest;

std::string mriPath() {
    const char* env = std::getenv("BRICKRAY_DATA_CACHE");
    std::string cache = env && *env ? env : std::string(BRICKRAY_SOURCE_DIR) + "/data-cache";
    return cache + "/ch2better.nii.gz";
}

TEST_F(GlTest, RealMriThroughBrickVerifyAndRender) {
    std::string input = mriPath();
    if (!std::filesystem::exists(input))
        GTEST_SKIP() << input << " is absent: run scripts/fetch_data.sh";
    std::string output = test::outputDir() + "/mri.brk";
    std::filesystem::remove(output);
    std::unique_ptr<VolumeSource> source = openVolumeSource(input);
    BrickingOptions options;
    options.syncToDisk = false;
    brickVolumeToFile(*source, output, options);
    BrkVerifyReport report = verifyBrkFile(output);
    EXPECT_GT(report.bricks, 1000u);

    BrkFile file(output);
    EXPECT_EQ(file.desc(0).dims, glm::ivec3(301, 370, 316));
    EXPECT_EQ(file.desc(0).spacing, glm::dvec3(0.5));
    BrickedVolume bricked = file.readBrickedVolume(0);
    DenseVolume dense = file.readDense(0);
    GpuBrickedVolume gpu = uploadAll(bricked);
    GpuSkipMaps maps(ShaderLibrary(), file.regionGrid(0, file.metadata().regionSize),
                     bricked.layout.gridDims(), bricked.layout.brickSize);
    GpuRaycaster raycaster;
    RenderSettings s;
    s.width = 96;
    s.height = 80;
    s.transferFunction = TransferFunction::parse("default");
    s.method = SkipMethod::Chebyshev;
    s.regionSize = file.metadata().regionSize;
    Camera camera = Camera::orbit(file.desc(0), 200, 15, 2.2);
    RenderStats stats;
    Image image = raycaster.render(gpu, &maps, camera, s, &stats);
    Image reference = renderReference(dense, camera, s);
    test::ImageDiff d = test::compareImages(image, reference);
    if (d.psnr < 40.0) test::writeComparison("real-mri", image, reference);
    EXPECT_GE(d.psnr, 40.0);
    EXPECT_LE(d.fractionOver, 0.01);
    EXPECT_GT(test::coverage(image), 0.3);  // the head fills much of the frame
    EXPECT_GT(stats.leaps, 0u);
}

}  // namespace
}  // namespace brickray
