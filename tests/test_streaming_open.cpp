// Opening a .brk for streaming without building what a choice needs first: the skip maps'
// bytes from the dims equal bytes() of built maps for every method and region size (coarser
// than a brick too), the region size chosen against the budget goes past the brick size, the
// residency tables' bytes from the index equal the textures the manager creates, and a budget too
// small is refused by openStreaming with the manager's own message (before any skip map or page
// table is built).
#include <algorithm>
#include <bit>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include <brickray/core/error.h>
#include <brickray/raycast/streaming_render.h>
#include <brickray/residency/pool_plan.h>
#include <brickray/residency/residency_manager.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

/// The message of the exception `f` throws ("" when it throws none).
std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return {};
}

class StreamingOpen : public test::GlTest {
  protected:
    void SetUp() override {
        test::GlTest::SetUp();
        path_ = test::brickedFile("gen:vessels:96", 16, "vessels96_b16");
        file_ = std::make_unique<BrkFile>(path_);
    }
    std::string path_;
    std::unique_ptr<BrkFile> file_;
};

TEST_F(StreamingOpen, SkipMapBytesFromTheDimsEqualTheBuiltMaps) {
    const BrickLayout& layout = file_->layout(0);
    GpuBrickedVolume all = uploadAllLevels(*file_, {false, 0}, 1.0);
    GpuRaycaster raycaster;
    Camera camera = Camera::orbit(file_->desc(0), 30, 20, 2.2);
    // Regions finer than a brick, of its size, and coarser (a brick occupied iff its region is).
    for (int region = file_->metadata().regionSize; region <= 4 * layout.brickSize; region *= 2)
        for (SkipMethod method :
             {SkipMethod::None, SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
              SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified}) {
            SCOPED_TRACE("region " + std::to_string(region) + " method " +
                         std::to_string(int(method)));
            GpuSkipMaps maps(ShaderLibrary(), file_->regionGrid(0, region), layout.gridDims(),
                             layout.brickSize);
            RenderSettings s = test::rampSettings(Interpolation::Nearest, 16);
            s.method = method;
            s.regionSize = region;
            all.feedback->resetCounters();
            raycaster.render(all, &maps, camera, s);  // builds what the method needs
            EXPECT_EQ(GpuSkipMaps::bytesFor((layout.volumeDims + region - 1) / region,
                                            layout.gridDims(), method),
                      maps.bytes());
            // Every level's maps and their stacks, as openStreaming builds them.
            std::unique_ptr<GpuSkipMaps> levels = levelSkipMaps(*file_, region);
            all.feedback->resetCounters();
            raycaster.render(all, levels.get(), camera, s);
            EXPECT_EQ(levelSkipMapsBytes(*file_, region, 0, method), levels->bytes());
            EXPECT_EQ(levels->hasLevelMaps(method), readsLevelMaps(method));
        }
}

TEST_F(StreamingOpen, TableBytesFromTheIndexEqualTheManagersTextures) {
    ResidencyOptions o;
    o.gpuBudget = uint64_t(64) << 20;
    ResidencyManager m(*file_, std::make_shared<BrkFileReader>(*file_), o);
    EXPECT_EQ(residencyTableBytes(*file_),
              m.volume().pageTable->bytes() + m.volume().constants.bytes());
}

TEST_F(StreamingOpen, ATooSmallBudgetIsRefusedWithTheManagersMessage) {
    RenderSettings s = test::rampSettings(Interpolation::Nearest, 64);
    ResidencyOptions o;
    o.gpuBudget = 512;  // bytes: below an eighth of every map but the coarsest
    const BrickLayout& layout = file_->layout(0);
    std::string opened =
        messageOf([&] { openStreaming(*file_, std::make_shared<BrkFileReader>(*file_), s, o); });
    // The coarsest maps are what openStreaming settles for here: one region spans the longest
    // axis (96 voxels: regions of 128, coarser than the bricks of 16); at half that size they
    // take over an eighth of the budget.
    const glm::ivec3 dims = layout.volumeDims;
    const int coarsest = int(std::bit_ceil(unsigned(std::max({dims.x, dims.y, dims.z}))));
    ASSERT_GT(coarsest, layout.brickSize);
    auto mapsAt = [&](int r) {
        return GpuSkipMaps::bytesFor((dims + r - 1) / r, layout.gridDims(), s.method);
    };
    ASSERT_GT(mapsAt(coarsest / 2) * 8, o.gpuBudget);
    const uint64_t maps = mapsAt(coarsest);
    o.otherGpuBytes = maps + GpuRaycaster::frameBytes(s);
    std::string managed =
        messageOf([&] { ResidencyManager(*file_, std::make_shared<BrkFileReader>(*file_), o); });
    EXPECT_NE(opened.find("needs at least"), std::string::npos) << opened;
    EXPECT_EQ(opened, managed);
}

TEST_F(StreamingOpen, ABudgetTheMapsAtTheBrickSizeCrowdOpensWithCoarserRegions) {
    // Bricks of 8 voxels, regions of 8: over a span of budgets from the floor up, each one
    // that opens must have the smallest R, doubled from 8, whose level-0 maps take at most an
    // eighth of it, and some must get R = 2B or more (before, R stopped at B: maps over an
    // eighth).
    std::string path = test::brickedFile("gen:rock:128", 8, "rock128_b8");
    BrkFile file(path);
    const BrickLayout& layout = file.layout(0);
    RenderSettings s = test::rampSettings(Interpolation::Nearest, 16);
    s.regionSize = 8;
    auto mapsAt = [&](int r) {
        return GpuSkipMaps::bytesFor((layout.volumeDims + r - 1) / r, layout.gridDims(), s.method);
    };
    std::vector<int> coarser;
    int withLevels = 0;
    for (uint64_t budget = 16 << 10; budget <= (1 << 20); budget += budget / 4) {
        int expected = s.regionSize;
        while (mapsAt(expected) * 8 > budget) expected *= 2;
        ResidencyOptions o;
        o.gpuBudget = budget;
        StreamingVolume v;
        try {
            v = openStreaming(file, std::make_shared<BrkFileReader>(file), s, o);
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("needs at least"), std::string::npos) << e.what();
            continue;
        }
        EXPECT_EQ(v.regionSize, expected) << "budget " << budget;
        if (v.regionSize > layout.brickSize) coarser.push_back(v.regionSize);
        // The coarse levels' maps get the finest size at which every map fits the eighth and
        // the coarse ones a quarter of level 0's.
        if (v.coarseRegionSize > 0) {
            const int c = v.coarseRegionSize;
            auto fits = [&](int size) {
                size_t all = levelSkipMapsBytes(file, v.regionSize, size, s.method);
                size_t level0 = mapsAt(v.regionSize);
                return all * 8 <= budget && (all - level0) * 4 <= level0;
            };
            EXPECT_TRUE(fits(c)) << "budget " << budget;
            if (c > file.metadata().regionSize) {
                EXPECT_FALSE(fits(c / 2)) << "budget " << budget;
            }
            EXPECT_TRUE(v.maps->hasLevelMaps(s.method)) << "budget " << budget;
            EXPECT_EQ(v.maps->levelCount(), file.levelCount());
            ++withLevels;
        }
    }
    EXPECT_FALSE(coarser.empty()) << "no budget opened with regions coarser than a brick";
    EXPECT_GT(withLevels, 0) << "no budget opened with the coarse levels' maps";
}

TEST_F(StreamingOpen, TheStatsSayHowLongOpeningAndTheFirstFrameTook) {
    // The time to a first image, part by part (bench/scale.sh charts it): every part is there,
    // positive, and written as measured (to 0.01 ms).
    RenderSettings s = test::rampSettings(Interpolation::Nearest, 64);
    ResidencyOptions o;
    o.gpuBudget = 64ull << 20;
    o.uploadBudget = 64 << 10;  // a few bricks a frame: several frames
    StreamingVolume v = openStreaming(*file_, std::make_shared<BrkFileReader>(*file_), s, o);
    EXPECT_GT(v.mapsMs, 0.0);
    EXPECT_GT(v.residencyMs, 0.0);
    GpuRaycaster raycaster;
    StreamedFrame f = renderStreaming(*v.residency, raycaster, v.maps.get(),
                                      Camera::orbit(file_->desc(0), 30, 20, 2.2), s, 50);
    ASSERT_GT(f.frames, 1);
    EXPECT_GT(f.firstFrameMs, 0.0);
    nlohmann::json j = nlohmann::json::parse(streamedStatsJson(f, *v.residency, &v, 12.5));
    EXPECT_NEAR(j["first_frame_ms"].get<double>(), f.firstFrameMs, 0.01);
    EXPECT_NEAR(j["frame_ms"].get<double>(), f.stats.frameMs, 0.01);
    EXPECT_NEAR(j["open_file_ms"].get<double>(), 12.5, 0.01);
    EXPECT_NEAR(j["open_maps_ms"].get<double>(), v.mapsMs, 0.01);
    EXPECT_NEAR(j["open_residency_ms"].get<double>(), v.residencyMs, 0.01);
    EXPECT_FALSE(
        nlohmann::json::parse(streamedStatsJson(f, *v.residency)).contains("open_maps_ms"));
}

}  // namespace
}  // namespace brickray
