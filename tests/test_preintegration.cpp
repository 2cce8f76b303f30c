// Pre-integrated classification (RenderSettings::preintegrated): the table the GPU builds equals
// the double oracle's, and its diagonal is the classic classification; the GPU's pre-integrated
// frame matches the CPU reference's; every lossless skipping method stays bit-identical to
// method none under it; and at a coarse step it is closer to a fine classic step than classic
// classification at the same step, where a narrow band lies between samples.
#include <algorithm>
#include <cmath>

#include <brickray/core/error.h>
#include <brickray/raycast/gpu_preintegration.h>
#include <brickray/raycast/preintegration.h>
#include <brickray/raycast/reference_renderer.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::Scene;

/// Pre-integrated DVR with method none (the out-of-core suites' frame, another function and step).
RenderSettings preintSettings(int size, const std::string& tf, double step) {
    RenderSettings s = test::rampSettings(Interpolation::Linear, size);
    s.transferFunction = TransferFunction::parse(tf);
    s.stepVoxels = step;
    s.method = SkipMethod::None;
    s.preintegrated = true;
    return s;
}

/// The classic classification of entry k at `step`, associated, as GpuRaycaster's table has it.
glm::dvec4 classicEntry(const std::vector<glm::vec4>& table, int k, double step) {
    glm::vec4 e = table[size_t(k)];
    double a = double(float(1.0 - std::pow(1.0 - double(e.a), step)));
    return {glm::dvec3(e.r, e.g, e.b) * a, a};
}

// Every entry of the GPU-built table against the oracle's entry(), within 1e-6 in each channel
// (measured at most 2.2e-7) (float rounding of sums of 1024 entries and of exp and log), and its
// diagonal against the classic classification within 5e-7 (measured at most 2.1e-7; float rounding
// of exp and log). For a ramp and for a narrow band, at a fine and a coarse step; the off-diagonal
// must differ from the diagonal's average somewhere (a table that ignored the front value would
// not).
TEST_F(GlTest, GpuTableEqualsTheDoubleOracle) {
    GpuPreintegration gpu;
    for (const char* spec : {"ramp:0.2:0.8", "band:0.45:0.47"})
        for (double step : {0.5, 2.0}) {
            SCOPED_TRACE(std::string(spec) + " step " + std::to_string(step));
            std::vector<glm::vec4> table = TransferFunction::parse(spec).sampleTable();
            EXPECT_GT(gpu.ensure(table, step), 0.0);
            EXPECT_EQ(gpu.ensure(table, step), 0.0) << "an unchanged table is rebuilt";
            std::vector<glm::vec4> built = gpu.download();
            PreintegratedTransfer oracle(table, step);
            int n = oracle.size();
            ASSERT_EQ(built.size(), size_t(n) * size_t(n));
            double worst = 0.0, worstDiagonal = 0.0, asymmetry = 0.0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    glm::dvec4 want = oracle.entry(i, j);
                    glm::dvec4 got(built[size_t(j) * size_t(n) + size_t(i)]);
                    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(got[c] - want[c]));
                    if (i == j) {
                        glm::dvec4 classic = classicEntry(table, i, step);
                        for (int c = 0; c < 4; ++c)
                            worstDiagonal = std::max(worstDiagonal, std::abs(got[c] - classic[c]));
                    }
                }
            for (int i = 0; i + 1 < n; ++i) {
                // The segment from entry i to i + 8 is not the mean of its two ends' samples.
                if (i + 8 >= n) break;
                glm::dvec4 seg(built[size_t(i + 8) * size_t(n) + size_t(i)]);
                glm::dvec4 ends = 0.5 * (glm::dvec4(built[size_t(i) * size_t(n + 1)]) +
                                         glm::dvec4(built[size_t(i + 8) * size_t(n + 1)]));
                asymmetry = std::max(asymmetry, std::abs(seg.a - ends.a));
            }
            std::printf("%s step %.1f: worst entry %.3g, worst diagonal %.3g\n", spec, step, worst,
                        worstDiagonal);
            EXPECT_LE(worst, 1e-6);
            EXPECT_LE(worstDiagonal, 5e-7);
            EXPECT_GT(asymmetry, 1e-3);
        }
}

// The oracle's closed form against a brute-force sum: a segment's opacity and colour from the
// mean extinction along 20000 points of the segment, each classified by linear interpolation of
// extinction and extinction-weighted colour between entries.
TEST(Preintegration, ClosedFormEqualsABruteForceIntegral) {
    std::vector<glm::vec4> table = TransferFunction::parse("band:0.3:0.32").sampleTable();
    const double step = 1.0;
    PreintegratedTransfer oracle(table, step);
    double last = double(table.size() - 1);
    auto at = [&](double x) {
        int k = std::min(int(std::floor(x)), int(table.size()) - 2);
        double f = x - k;
        glm::dvec4 a(0.0), b(0.0);
        for (int m = 0; m < 2; ++m) {
            glm::vec4 e = table[size_t(k + m)];
            double s = preintExtinction(e.a, step);
            (m ? b : a) = glm::dvec4(s, s * glm::dvec3(e.r, e.g, e.b));
        }
        return a * (1.0 - f) + b * f;
    };
    for (auto [front, back] : {std::pair{0.25, 0.4},
                               {0.4, 0.25},
                               {0.305, 0.3051},
                               {0.31, 0.31},
                               {0.0, 1.0},
                               {0.3, 0.33}}) {
        const int steps = 20000;
        glm::dvec4 sum(0.0);
        for (int k = 0; k < steps; ++k)
            sum += at((front + (back - front) * (k + 0.5) / steps) * last);
        glm::dvec4 mean = sum / double(steps);
        glm::dvec4 s = oracle.segment(front, back);
        EXPECT_NEAR(s.a, -std::expm1(-mean.x), 1e-6) << front << " " << back;
        if (mean.x > 0.0) {
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(s[c], mean[c + 1] / mean.x, 1e-5) << front << " " << back;
        }
    }
    // A band between two samples: the classic classification sees nothing at either end.
    EXPECT_EQ(table[size_t(0.25 * last)].a, 0.0f);
    EXPECT_EQ(table[size_t(0.4 * last)].a, 0.0f);
    EXPECT_GT(oracle.segment(0.25, 0.4).a, 0.01);
}

// The GPU's pre-integrated frame against the CPU reference's (the closed form in double, where
// the GPU interpolates its table bilinearly): with trilinear interpolation in the shader, at least
// 60 dB (measured 72.5-110 dB), the frame not blank, and far from the classic reference of the same
// step, shaded (bone) or not (the band).
TEST_F(GlTest, GpuFrameMatchesThePreintegratedReference) {
    Scene scene(generate("rock", {48, 44, 40}), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    for (const char* tf : {"band:0.45:0.47", "bone"})
        for (double step : {1.0, 2.0}) {
            SCOPED_TRACE(std::string(tf) + " step " + std::to_string(step));
            RenderSettings s = preintSettings(64, tf, step);
            s.interpolation = Interpolation::LinearExact;
            s.method = SkipMethod::Chebyshev;
            s.shade = std::string(tf) == "bone";  // the segment's colour lit at its back sample
            std::vector<float> gpuDepth, refDepth;
            RenderStats stats;
            Image gpu = scene.render(camera, s, &stats, &gpuDepth);
            Image ref = renderReference(scene.volume, camera, s, {}, nullptr, &refDepth);
            s.preintegrated = false;
            Image classic = renderReference(scene.volume, camera, s);
            test::ImageDiff d = test::compareImages(gpu, ref);
            double classicPsnr = test::compareImages(gpu, classic).psnr;
            std::printf(
                "%s step %.0f: GPU to the pre-integrated reference %.2f dB, to classic "
                "%.2f dB, coverage %.3f\n",
                tf, step, d.psnr, classicPsnr, test::coverage(gpu));
            if (d.psnr < 60.0) test::writeComparison("preint-gpu-vs-ref", gpu, ref);
            EXPECT_GE(d.psnr, 60.0);
            EXPECT_LT(classicPsnr, d.psnr - 10.0);
            EXPECT_GE(test::coverage(gpu), 0.1);
            size_t hits = 0;
            for (size_t i = 0; i < gpuDepth.size(); ++i)
                if (!std::isinf(gpuDepth[i]) && !std::isinf(refDepth[i])) ++hits;
            EXPECT_GT(hits, 500u);
        }
}

// Every lossless method gives method none's image and depth bit for bit under pre-integration:
// a skip starts only where the segment ending at the skipped sample is empty too, and the first
// sample after a skip re-reads the one before it. A narrow band between empty regions is where a
// skip that started one sample early would lose a segment.
TEST_F(GlTest, EveryLosslessMethodEqualsNoneUnderPreintegration) {
    const SkipMethod methods[] = {SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                                  SkipMethod::ChebyshevAniso};
    uint64_t noneSamples = 0, skippedSamples = 0;
    for (const char* volume : {"vessels", "shell", "sphere"}) {
        Scene scene(generate(volume, {45, 38, 33}), 16, 8);
        for (double az : {30.0, 200.0})
            for (const char* tf : {"vessels", "band:0.45:0.5", "default"})
                for (bool jitter : {false, true}) {
                    std::string what = std::string(volume) + " az " + std::to_string(int(az)) +
                                       " " + tf + (jitter ? " jittered" : "");
                    SCOPED_TRACE(what);
                    Camera camera =
                        Camera::orbit(scene.volume.desc(), az, 20, az > 100 ? 0.3 : 2.2);
                    RenderSettings s = preintSettings(48, tf, 1.0);
                    s.jitter = jitter;
                    std::vector<float> noneDepth;
                    RenderStats noneStats;
                    Image none = scene.render(camera, s, &noneStats, &noneDepth);
                    EXPECT_GE(test::coverage(none), 0.01);
                    noneSamples += noneStats.samples;
                    for (SkipMethod m : methods) {
                        s.method = m;
                        std::vector<float> depth;
                        RenderStats stats;
                        Image img = scene.render(camera, s, &stats, &depth);
                        test::ImageDiff d = test::compareImages(img, none);
                        if (d.differing)
                            test::writeComparison("preint-lossless-" + std::string(volume) + "-" +
                                                      std::string(skipMethodName(m)),
                                                  img, none);
                        EXPECT_EQ(d.differing, 0u) << skipMethodName(m) << " max " << d.maxAbs;
                        EXPECT_EQ(depth, noneDepth) << skipMethodName(m);
                        EXPECT_LE(stats.samples, noneStats.samples) << skipMethodName(m);
                        if (m == SkipMethod::Chebyshev) skippedSamples += stats.samples;
                    }
                    s.method = SkipMethod::None;
                }
    }
    EXPECT_LT(skippedSamples, noneSamples * 3 / 4) << "chebyshev skipped little or nothing";
}

/// A slab of 200 over voxels x in [25, 38] of a 48^3 volume, 0 elsewhere: its faces lie a voxel
/// and a half past the regions (of 8) that stay empty around them, so that the first sample after
/// a skip can be on the face, where the segment from the sample before it differs from the
/// sample alone.
DenseVolume slabPastRegionBorders() {
    DenseVolume v({48, 48, 48}, VoxelType::U8);
    for (int z = 0; z < 48; ++z)
        for (int y = 0; y < 48; ++y)
            for (int x = 25; x <= 38; ++x) v.at(x, y, z) = 200.0f;
    v.updateValueRange();
    return v;
}

// Where a skip ends next to a steep face, the first sample after it must be composited with the
// lattice sample before it, re-read as method none took it (not as a segment of its own value).
TEST_F(GlTest, TheSampleBeforeALandingIsReadAgain) {
    Scene scene(slabPastRegionBorders(), 16, 8);
    for (double step : {1.0, 2.0})
        for (double az : {10.0, 70.0, 190.0, 250.0}) {
            SCOPED_TRACE("step " + std::to_string(step) + " az " + std::to_string(az));
            Camera camera = Camera::orbit(scene.volume.desc(), az, 25, 2.2);
            RenderSettings s = preintSettings(64, "band:0.4:0.5", step);
            s.interpolation = Interpolation::LinearExact;
            std::vector<float> noneDepth;
            Image none = scene.render(camera, s, nullptr, &noneDepth);
            EXPECT_GE(test::coverage(none), 0.05);
            for (SkipMethod m :
                 {SkipMethod::Occupancy, SkipMethod::Chebyshev, SkipMethod::ChebyshevAniso}) {
                s.method = m;
                std::vector<float> depth;
                RenderStats stats;
                Image img = scene.render(camera, s, &stats, &depth);
                EXPECT_GT(stats.leaps, 0u) << skipMethodName(m);
                EXPECT_EQ(test::compareImages(img, none).differing, 0u) << skipMethodName(m);
                EXPECT_EQ(depth, noneDepth) << skipMethodName(m);
            }
        }
}

/// A ball whose value falls smoothly from 255 inside to 0 outside over `width` voxels around
/// radius 0.3 of the edge (f32): a band of the value range is a shell of about width / 20.
DenseVolume smoothBall(int edge, float width) {
    DenseVolume v({edge, edge, edge}, VoxelType::F32);
    glm::vec3 centre(0.5f * float(edge));
    for (int z = 0; z < edge; ++z)
        for (int y = 0; y < edge; ++y)
            for (int x = 0; x < edge; ++x) {
                float r = glm::length(glm::vec3(x, y, z) + 0.5f - centre);
                v.at(x, y, z) =
                    255.0f * std::clamp(0.5f - (r - 0.3f * float(edge)) / width, 0.0f, 1.0f);
            }
    v.updateValueRange();
    return v;
}

// What pre-integration buys: against the classic CPU reference at step 0.125, an opaque narrow
// band (a shell under a voxel thick on a smooth ball, which step 0.125 resolves) is much closer
// at steps 1 and 2 with pre-integration than without, where the samples straddle the shell
// (measured 53.0 against 24.8 dB at step 1, 45.9 against 16.5 dB at step 2).
TEST_F(GlTest, PreintegrationAtACoarseStepIsCloserToAFineStep) {
    Scene scene(smoothBall(64, 16.0f), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    RenderSettings fine = preintSettings(96, "band:0.45:0.47", 0.125);
    fine.preintegrated = false;
    Image reference = renderReference(scene.volume, camera, fine);
    EXPECT_GE(test::coverage(reference), 0.1);
    for (double step : {1.0, 2.0}) {
        RenderSettings s = preintSettings(96, "band:0.45:0.47", step);
        s.method = SkipMethod::Chebyshev;
        double preint = test::compareImages(scene.render(camera, s), reference).psnr;
        s.preintegrated = false;
        double classic = test::compareImages(scene.render(camera, s), reference).psnr;
        std::printf(
            "step %.0f: PSNR to classic step 0.125 %.2f dB pre-integrated, %.2f dB "
            "classic\n",
            step, preint, classic);
        EXPECT_GT(preint, classic + 10.0) << "step " << step;
    }
}

// A 2D transfer function has no pre-integrated table: the settings are refused, by name.
TEST(Preintegration, A2DTransferFunctionIsRefused) {
    RenderSettings s = preintSettings(8, "default", 1.0);
    s.transferFunction2D = TransferFunction2D{};
    EXPECT_THROW(
        {
            try {
                validate(s);
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find("pre-integration"), std::string::npos);
                throw;
            }
        },
        InputError);
    // Iso and MIP ignore the flag.
    s.transferFunction2D.reset();
    s.mode = RenderMode::Iso;
    EXPECT_FALSE(usesPreintegration(s));
    s.mode = RenderMode::Dvr;
    EXPECT_TRUE(usesPreintegration(s));
}

}  // namespace
}  // namespace brickray
