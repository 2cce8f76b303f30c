// Jitter (RenderSettings::jitter): each ray's lattice starts a hashed fraction of a step from the
// eye. The hash is the same 32-bit arithmetic in C++ and GLSL; a jittered frame is the same in
// every run; the GPU walks the reference's jittered lattice; every lossless skipping method stays
// bit-identical to method none under it, in every mode; and the rings of a coarse step turn into
// noise that a box filter averages out, so that the filtered image gets closer to a fine step.
#include <cmath>
#include <set>

#include <brickray/core/image.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>

#include <br_shared.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::Scene;

RenderSettings jitterSettings(int size, const std::string& tf, double step, bool jitter) {
    RenderSettings s;
    s.width = s.height = size;
    s.stepVoxels = step;
    s.transferFunction = TransferFunction::parse(tf);
    s.regionSize = 8;
    s.jitter = jitter;
    return s;
}

// The hash is a fraction in [0, 1) with 24 bits, spread over pixels and frames: distinct for
// almost every pixel of a 64 x 64 block and different between frames. Its first values are
// pinned, so that a change to the arithmetic (which would also change every jittered image) is
// seen here, in C++, not only as a GPU image that moved.
TEST(Jitter, HashIsAFractionSpreadOverPixelsAndFrames) {
    std::set<double> seen;
    double sum = 0.0;
    for (uint32_t y = 0; y < 64; ++y)
        for (uint32_t x = 0; x < 64; ++x) {
            double j = shared::br_jitter(x, y, 0);
            ASSERT_GE(j, 0.0);
            ASSERT_LT(j, 1.0);
            EXPECT_EQ(j * 16777216.0, std::floor(j * 16777216.0));  // 24 bits: exact in float
            seen.insert(j);
            sum += j;
        }
    EXPECT_GE(seen.size(), 4090u);
    EXPECT_NEAR(sum / 4096.0, 0.5, 0.02);
    EXPECT_NE(shared::br_jitter(3, 5, 0), shared::br_jitter(3, 5, 1));
    EXPECT_EQ(shared::br_pcgHash(0u), 129708002u);
    EXPECT_EQ(shared::br_pcgHash(1u), 2831084092u);
}

TEST_F(GlTest, JitteredFramesAreTheSameInEveryRunAndDifferFromUnjittered) {
    Scene scene(generate("rock", {48, 44, 40}), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    RenderSettings s = jitterSettings(64, "bone", 1.0, true);
    s.method = SkipMethod::Chebyshev;
    Image a = scene.render(camera, s), b = scene.render(camera, s);
    EXPECT_EQ(test::compareImages(a, b).differing, 0u);
    EXPECT_GE(test::coverage(a), 0.2);
    s.jitter = false;
    Image plain = scene.render(camera, s);
    EXPECT_GT(test::compareImages(a, plain).differing, 1000u);
    // Another frame of a sequence, another pattern.
    s.jitter = true, s.frame = 1;
    EXPECT_GT(test::compareImages(a, scene.render(camera, s)).differing, 1000u);
}

// The GPU and the CPU reference start each ray at the same jittered point: with trilinear
// interpolation computed in the shader (no 8-bit hardware weights) the jittered GPU frame is
// within float rounding of the jittered reference (at least 80 dB; measured 96-116 dB), far
// from the unjittered reference, and both put every hit at the same distance from the eye.
TEST_F(GlTest, JitteredGpuFrameMatchesTheJitteredReference) {
    Scene scene(generate("rock", {48, 44, 40}), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip}) {
        SCOPED_TRACE(int(mode));
        RenderSettings s = jitterSettings(64, "bone", 2.0, true);
        s.mode = mode;
        s.isoValue = 128.0;
        s.interpolation = Interpolation::LinearExact;
        std::vector<float> gpuDepth, refDepth;
        Image gpu = scene.render(camera, s, nullptr, &gpuDepth);
        Image ref = renderReference(scene.volume, camera, s, {}, nullptr, &refDepth);
        s.jitter = false;
        Image plainRef = renderReference(scene.volume, camera, s);
        test::ImageDiff d = test::compareImages(gpu, ref);
        test::ImageDiff plain = test::compareImages(gpu, plainRef);
        if (d.psnr < 80.0) test::writeComparison("jitter-gpu-vs-ref", gpu, ref);
        EXPECT_GE(d.psnr, 80.0);
        EXPECT_EQ(d.fractionOver, 0.0);
        EXPECT_LT(plain.psnr, 60.0);
        size_t hits = 0;
        for (size_t i = 0; i < gpuDepth.size(); ++i) {
            EXPECT_EQ(std::isinf(gpuDepth[i]), std::isinf(refDepth[i])) << "pixel " << i;
            if (std::isinf(gpuDepth[i]) || std::isinf(refDepth[i])) continue;
            ++hits;
            // Iso depth is refined between samples; DVR and MIP depth is a sample's t.
            EXPECT_NEAR(gpuDepth[i], refDepth[i], 1e-3 * refDepth[i] + 0.01) << "pixel " << i;
        }
        EXPECT_GT(hits, 500u);
    }
}

// Lossless skipping stays lossless on the jittered lattice: every method walks it from the same
// origin and resumes on its points.
TEST_F(GlTest, EveryLosslessMethodEqualsNoneUnderJitter) {
    Scene scene(generate("vessels", {45, 38, 33}), 16, 8);
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso, RenderMode::Mip})
        for (double az : {30.0, 200.0}) {
            SCOPED_TRACE(std::to_string(int(mode)) + " az " + std::to_string(az));
            Camera camera = Camera::orbit(scene.volume.desc(), az, 20, az > 100 ? 0.3 : 2.2);
            RenderSettings s = jitterSettings(48, "vessels", 0.5, true);
            s.mode = mode;
            s.isoValue = 128.0;
            std::vector<float> noneDepth;
            Image none = scene.render(camera, s, nullptr, &noneDepth);
            EXPECT_GE(test::coverage(none), 0.02);
            for (SkipMethod m : {SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                                 SkipMethod::ChebyshevAniso}) {
                s.method = m;
                std::vector<float> depth;
                Image img = scene.render(camera, s, nullptr, &depth);
                EXPECT_EQ(test::compareImages(img, none).differing, 0u) << skipMethodName(m);
                if (mode == RenderMode::Iso) {
                    EXPECT_EQ(depth, noneDepth) << skipMethodName(m);
                }
            }
        }
}

/// PSNR (over all channels) of `a` against `b` after both are box-filtered by `factor`.
double filteredPsnr(const Image& a, const Image& b, int factor) {
    return test::compareImages(downsampleBox(a, factor), downsampleBox(b, factor)).psnr;
}

// What jitter buys, against a fine step (0.125, no jitter) of the CPU reference: at steps 1 and 2
// a regular lattice draws rings whose error is coherent over many pixels; jittered, the error is
// per-pixel noise of about the same power (so per-pixel PSNR hardly moves) that averages out over
// a block. After a 4 x 4 box filter, the jittered frames are measurably closer to the fine step.
TEST(Jitter, RingsBecomeNoiseThatABoxFilterAveragesOut) {
    DenseVolume volume = generate("rock", {48, 44, 40});
    Camera camera = Camera::orbit(volume.desc(), 30, 20, 2.2);
    Image fine = renderReference(volume, camera, jitterSettings(128, "bone", 0.125, false));
    EXPECT_GE(test::coverage(fine), 0.2);
    for (double step : {1.0, 2.0}) {
        Image plain = renderReference(volume, camera, jitterSettings(128, "bone", step, false));
        Image jittered = renderReference(volume, camera, jitterSettings(128, "bone", step, true));
        double plainPsnr = test::compareImages(plain, fine).psnr;
        double jitterPsnr = test::compareImages(jittered, fine).psnr;
        double plainFiltered = filteredPsnr(plain, fine, 4);
        double jitterFiltered = filteredPsnr(jittered, fine, 4);
        std::printf(
            "step %.0f: PSNR to step 0.125 %.2f dB plain, %.2f dB jittered; after a 4x4 "
            "box filter %.2f dB plain, %.2f dB jittered\n",
            step, plainPsnr, jitterPsnr, plainFiltered, jitterFiltered);
        EXPECT_GT(jitterFiltered, plainFiltered + 1.0) << "step " << step;
    }
}

}  // namespace
}  // namespace brickray
