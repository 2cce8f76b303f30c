// A step that follows the data (RenderSettings::adaptiveStep, adaptive_step.h): the rule is a
// function of the lattice index alone, so every lossless skipping method gives method none's
// image bit for bit under it; the GPU frame matches the CPU reference that follows the same
// rule; a bound too small for any region with opacity changes nothing; and a larger one takes
// fewer samples, each long step within the stated error of the fine image.
#include <cmath>

#include <br_shared.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/error.h>
#include <brickray/raycast/adaptive_step.h>
#include <brickray/raycast/reference_renderer.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::Scene;

/// Low opacity over most of the range, so that regions get long steps: DVR, step 0.5.
RenderSettings adaptiveSettings(int size, double bound) {
    RenderSettings s = test::rampSettings(Interpolation::LinearExact, size);
    s.transferFunction = TransferFunction::parse("points:0,0;0.25,0;1,0.03");
    s.method = SkipMethod::None;
    s.adaptiveStep = bound;
    return s;
}

TEST(AdaptiveStep, ShiftsFollowTheLimitsOfTheTable) {
    // Plateaus of three entries at opacity 0, 0.001, 0.01 and 0.1 per step: with E = 0.05,
    // a_1 = 0.0253, a_2 = 0.0127, a_3 = 0.0064, a_4 = 0.0032.
    std::vector<glm::vec4> table;
    for (float a : {0.0f, 0.001f, 0.01f, 0.1f})
        for (int k = 0; k < 3; ++k) table.push_back({1, 1, 1, a});
    std::vector<uint32_t> prefix = adaptivePrefix(table, 0.05);
    ASSERT_EQ(prefix.size(), size_t(shared::BR_ADAPTIVE_SHIFTS) * 13);
    // A range on a plateau's middle entry (tableRange reaches the entries either side of it).
    auto at = [&](int plateau) {
        float c = float(3 * plateau + 1) / 11.0f;
        return adaptiveShift(prefix, 12, c, c);
    };
    EXPECT_EQ(at(0), 4);
    EXPECT_EQ(at(1), 4);  // 0.001 <= a_4
    EXPECT_EQ(at(2), 2);  // a_3 < 0.01 <= a_2
    EXPECT_EQ(at(3), 0);  // 0.1 > a_1
    EXPECT_EQ(adaptiveShift(prefix, 12, 0.0f, 1.0f), 0) << "the range's largest opacity decides";
    EXPECT_EQ(adaptiveShift(prefix, 12, 0.0f, 4.0f / 11.0f), 4) << "0 and 0.001 only";
    EXPECT_EQ(adaptiveShift(prefix, 12, 1.0f, 0.0f), 4) << "a region without values";
    EXPECT_TRUE(adaptiveStepsMatter(table, prefix));
    // Only 0 and opacities over a_1: long steps could only pass through opacity 0.
    std::vector<glm::vec4> steep = {{1, 1, 1, 0}, {1, 1, 1, 0}, {1, 1, 1, 0.1f}, {1, 1, 1, 0.5f}};
    EXPECT_FALSE(adaptiveStepsMatter(steep, adaptivePrefix(steep, 0.05)));
    // 2^s steps at the limit hold the bound.
    for (int s = 1; s <= shared::BR_ADAPTIVE_SHIFTS; ++s) {
        double limit = 1.0 - std::pow(1.0 - 0.05, std::ldexp(1.0, -s));
        EXPECT_NEAR(1.0 - std::pow(1.0 - limit, std::ldexp(1.0, s)), 0.05, 1e-12);
    }
}

TEST(AdaptiveStep, RefusedWherePreintegrationOrA2DFunctionClassifies) {
    RenderSettings s = adaptiveSettings(16, 0.05);
    s.preintegrated = true;
    EXPECT_THROW(validate(s), InputError);
    s.preintegrated = false;
    s.adaptiveStep = 0.7;
    EXPECT_THROW(validate(s), InputError);
    s.adaptiveStep = -0.1;
    EXPECT_THROW(validate(s), InputError);
}

// Every lossless method gives none's image and depth bit for bit: a skip passes only samples of
// opacity 0, and which samples are taken depends on the lattice index alone.
TEST_F(GlTest, EveryLosslessMethodEqualsNoneUnderAdaptiveSteps) {
    const SkipMethod methods[] = {SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                                  SkipMethod::ChebyshevAniso};
    for (const char* volume : {"vessels", "rock"}) {
        Scene scene(generate(volume, {45, 38, 33}), 16, 8);
        for (double az : {30.0, 200.0})
            for (bool jitter : {false, true}) {
                SCOPED_TRACE(std::string(volume) + " az " + std::to_string(int(az)) +
                             (jitter ? " jittered" : ""));
                Camera camera = Camera::orbit(scene.volume.desc(), az, 20, az > 100 ? 0.3 : 2.2);
                RenderSettings s = adaptiveSettings(48, 0.05);
                s.jitter = jitter;
                std::vector<float> noneDepth;
                RenderStats noneStats, fineStats;
                Image none = scene.render(camera, s, &noneStats, &noneDepth);
                EXPECT_GE(test::coverage(none), 0.01);
                RenderSettings fine = s;
                fine.adaptiveStep = 0.0;
                scene.render(camera, fine, &fineStats);
                EXPECT_LT(noneStats.samples, fineStats.samples) << "no long steps were taken";
                for (SkipMethod m : methods) {
                    s.method = m;
                    std::vector<float> depth;
                    Image img = scene.render(camera, s, nullptr, &depth);
                    test::ImageDiff d = test::compareImages(img, none);
                    if (d.differing)
                        test::writeComparison("adaptive-lossless-" + std::string(volume) + "-" +
                                                  std::string(skipMethodName(m)),
                                              img, none);
                    EXPECT_EQ(d.differing, 0u) << skipMethodName(m) << " max " << d.maxAbs;
                    EXPECT_EQ(depth, noneDepth) << skipMethodName(m);
                }
            }
    }
}

// The GPU follows the rule the CPU reference follows (same regions, same table): within float
// rounding, and far closer to it than to the fine image.
TEST_F(GlTest, GpuFrameMatchesTheAdaptiveReference) {
    Scene scene(generate("rock", {48, 44, 40}), 16, 8);
    RegionGrid regions = computeRegionMinMax(scene.bricked, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    for (double bound : {0.02, 0.1}) {
        SCOPED_TRACE("bound " + std::to_string(bound));
        RenderSettings s = adaptiveSettings(64, bound);
        s.method = SkipMethod::Chebyshev;
        RenderStats gpuStats, refStats;
        Image gpu = scene.render(camera, s, &gpuStats);
        ReferenceOptions o;
        o.adaptiveRegions = &regions;
        Image ref = renderReference(scene.volume, camera, s, o, &refStats);
        RenderSettings fine = s;
        fine.adaptiveStep = 0.0;
        Image fineRef = renderReference(scene.volume, camera, fine);
        test::ImageDiff d = test::compareImages(gpu, ref);
        double finePsnr = test::compareImages(gpu, fineRef).psnr;
        std::printf(
            "bound %.2f: GPU to the adaptive reference %.2f dB, to the fine one %.2f dB, "
            "samples %llu of the reference's %llu\n",
            bound, d.psnr, finePsnr, (unsigned long long)gpuStats.samples,
            (unsigned long long)refStats.samples);
        if (d.psnr < 60.0) test::writeComparison("adaptive-gpu-vs-ref", gpu, ref);
        EXPECT_GE(d.psnr, 60.0);
        EXPECT_GE(test::coverage(gpu), 0.1);
        EXPECT_LT(finePsnr, d.psnr) << "the adaptive image must be the adaptive reference's";
        ReferenceOptions missing;
        EXPECT_THROW(renderReference(scene.volume, camera, s, missing), InputError);
    }
}

// A bound below every non-zero opacity gives long steps only where opacity is 0 everywhere:
// the image is the fine one bit for bit. A larger bound takes fewer samples and is no more
// accurate (the reference test above is the oracle for what each bound draws).
TEST_F(GlTest, TheErrorFollowsTheBound) {
    Scene scene(generate("vessels", {48, 44, 40}), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 40, 25, 2.2);
    RenderSettings fine = adaptiveSettings(64, 0.0);
    fine.method = SkipMethod::ChebyshevAniso;
    RenderStats fineStats;
    Image fineImage = scene.render(camera, fine, &fineStats);
    RenderSettings tiny = fine;
    tiny.adaptiveStep = 1e-9;
    EXPECT_EQ(test::compareImages(scene.render(camera, tiny), fineImage).differing, 0u);
    double lastPsnr = std::numeric_limits<double>::infinity();
    uint64_t lastSamples = fineStats.samples;
    for (double bound : {0.005, 0.02, 0.08}) {
        RenderSettings s = fine;
        s.adaptiveStep = bound;
        RenderStats stats;
        Image img = scene.render(camera, s, &stats);
        test::ImageDiff d = test::compareImages(img, fineImage);
        std::printf("bound %.3f: %.2f dB to the fine image, max %.2f/255, samples %llu of %llu\n",
                    bound, d.psnr, d.maxAbs, (unsigned long long)stats.samples,
                    (unsigned long long)fineStats.samples);
        EXPECT_LE(stats.samples, lastSamples);
        EXPECT_LE(d.psnr, lastPsnr + 1e-9) << "a larger bound cannot be more accurate here";
        lastPsnr = d.psnr;
        lastSamples = stats.samples;
    }
    EXPECT_LT(lastSamples, fineStats.samples * 3 / 4) << "long steps must save samples";
}

}  // namespace
}  // namespace brickray
