// First light, checked against oracles: the GPU ray caster against the CPU reference renderer
// (3 volumes x 4 cameras), bricked against one dense texture (no seams, any brick size, any
// slot layout), trilinear sampling of a linear ramp at brick faces, and the page-table kinds.
#include <cmath>
#include <numeric>

#include <brickray/bricking/bricker.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/gpu_skip_maps.h>
#include <brickray/raycast/reference_renderer.h>

#include <br_shared.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::raycaster;

/// Converts a u8 generated volume to another storage type, rescaling its values.
DenseVolume convert(DenseVolume v, VoxelType type, double scale) {
    for (float& x : v.values()) x = float(double(x) * scale);
    v.desc().type = type;
    double lo = v.desc().valueMin * scale, hi = v.desc().valueMax * scale;
    v.desc().valueMin = std::min(lo, hi);
    v.desc().valueMax = std::max(lo, hi);
    return v;
}

RenderSettings settings(int w, int h, Interpolation interp, const std::string& tf) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.stepVoxels = 0.5;
    s.interpolation = interp;
    s.transferFunction = TransferFunction::parse(tf);
    return s;
}

Image renderBricked(const DenseVolume& v, const Camera& c, const RenderSettings& s, int brickSize,
                    uint32_t shuffle = 0, RenderStats* stats = nullptr) {
    GpuBrickedVolume gpu =
        uploadAll(brickVolume(v, brickSize, 1), {usesHardwareFilter(s.interpolation), shuffle});
    return raycaster().render(gpu, c, s, stats);
}

Image renderDense(const DenseVolume& v, const Camera& c, const RenderSettings& s) {
    GpuDenseVolume gpu = uploadDense(v, usesHardwareFilter(s.interpolation));
    return raycaster().render(gpu, c, s);
}

double alphaStdDev(const Image& image) {
    double mean = 0, sq = 0;
    for (const glm::vec4& p : image.pixels) mean += p.a, sq += double(p.a) * p.a;
    mean /= double(image.pixels.size());
    return std::sqrt(std::max(0.0, sq / double(image.pixels.size()) - mean * mean));
}

// ---- GPU against the CPU reference ------------------------------------------------------

struct CameraCase {
    const char* name;
    double az, el, dist;
};
const CameraCase kCameras[] = {
    {"oblique", 30, 20, 2.2},
    {"axis", 0, 0,
     2.0},  // looking straight down -x; the centre ray of an odd image is axis-parallel
    {"inside", 15, 10, 0.2},  // the eye is inside the volume
    {"below", 200, -55, 1.8},
};

struct VolumeCase {
    const char* name;
    const char* tf;
    double minCoverage;  // of the oblique view; every camera sees at least a fifth of it
};
const VolumeCase kVolumes[] = {
    {"shell", "default", 0.15}, {"rock", "bone", 0.3}, {"vessels", "vessels", 0.04}};

class GpuAgainstReference : public GlTest,
                            public ::testing::WithParamInterface<std::tuple<int, int>> {};

// Tolerance (stated in docs/ARCHITECTURE.md): PSNR >= 40 dB and at most 1% of channels more
// than 2/255 apart. The GPU differs from the oracle by float arithmetic and by hardware
// trilinear filtering with about 8 fractional weight bits.
TEST_P(GpuAgainstReference, WithinTolerance) {
    const VolumeCase& vc = kVolumes[std::get<0>(GetParam())];
    const CameraCase& cc = kCameras[std::get<1>(GetParam())];
    DenseVolume volume = generate(vc.name, {64, 56, 48});
    Camera camera = Camera::orbit(volume.desc(), cc.az, cc.el, cc.dist);
    RenderSettings s = settings(95, 81, Interpolation::Linear, vc.tf);
    RenderStats gpuStats, refStats;
    Image gpu = renderBricked(volume, camera, s, 16, 0, &gpuStats);
    Image ref = renderReference(volume, camera, s, {}, &refStats);
    test::ImageDiff d = test::compareImages(gpu, ref);
    std::string name = std::string("gpu-vs-ref-") + vc.name + "-" + cc.name;
    if (d.psnr < 40.0 || d.fractionOver > 0.01) test::writeComparison(name, gpu, ref);
    EXPECT_GE(d.psnr, 40.0) << name;
    EXPECT_LE(d.fractionOver, 0.01) << name;
    // Not trivially empty or flat.
    EXPECT_GE(test::coverage(gpu), vc.minCoverage / 5.0) << name;
    EXPECT_GT(alphaStdDev(gpu), 0.02) << name;
    // Both walk the same lattice: the sample counts agree up to rays that graze the box.
    EXPECT_NEAR(double(gpuStats.samples), double(refStats.samples),
                0.002 * double(refStats.samples) + 50)
        << name;
    EXPECT_EQ(gpuStats.rays, uint64_t(95 * 81));
}

INSTANTIATE_TEST_SUITE_P(VolumesAndCameras, GpuAgainstReference,
                         ::testing::Combine(::testing::Range(0, 3), ::testing::Range(0, 4)),
                         [](const auto& tp) {
                             return std::string(kVolumes[std::get<0>(tp.param)].name) + "_" +
                                    kCameras[std::get<1>(tp.param)].name;
                         });

TEST_F(GlTest, ObliqueViewsCoverWhatTheyShould) {
    for (const VolumeCase& vc : kVolumes) {
        DenseVolume volume = generate(vc.name, {64, 56, 48});
        Image gpu = renderBricked(volume, Camera::orbit(volume.desc(), 30, 20, 2.2),
                                  settings(95, 81, Interpolation::Linear, vc.tf), 16);
        EXPECT_GE(test::coverage(gpu), vc.minCoverage) << vc.name;
        EXPECT_LE(test::coverage(gpu), 0.95) << vc.name;
    }
}

// ---- No seams: bricked against dense --------------------------------------------------

struct SeamCase {
    int brickSize;
    VoxelType type;
    double scale;
    uint32_t shuffle;
};

class NoSeams : public GlTest, public ::testing::WithParamInterface<SeamCase> {};

TEST_P(NoSeams, NearestIsBitIdenticalToDense) {
    SeamCase c = GetParam();
    DenseVolume volume = convert(generate("vessels", {45, 37, 29}), c.type, c.scale);
    Camera camera = Camera::orbit(volume.desc(), 35, 25, 1.9);
    RenderSettings s = settings(96, 80, Interpolation::Nearest, "vessels");
    Image bricked = renderBricked(volume, camera, s, c.brickSize, c.shuffle);
    Image dense = renderDense(volume, camera, s);
    test::ImageDiff d = test::compareImages(bricked, dense);
    if (d.differing)
        test::writeComparison("seams-nearest-" + std::to_string(c.brickSize), bricked, dense);
    EXPECT_EQ(d.differing, 0u);
    EXPECT_GT(test::coverage(dense), 0.03);
}

TEST_P(NoSeams, ShaderTrilinearIsBitIdenticalToDense) {
    SeamCase c = GetParam();
    DenseVolume volume = convert(generate("rock", {45, 37, 29}), c.type, c.scale);
    Camera camera = Camera::orbit(volume.desc(), 35, 25, 1.9);
    RenderSettings s = settings(96, 80, Interpolation::LinearExact, "bone");
    Image bricked = renderBricked(volume, camera, s, c.brickSize, c.shuffle);
    Image dense = renderDense(volume, camera, s);
    test::ImageDiff d = test::compareImages(bricked, dense);
    if (d.differing)
        test::writeComparison("seams-exact-" + std::to_string(c.brickSize), bricked, dense);
    EXPECT_EQ(d.differing, 0u);
    EXPECT_GT(test::coverage(dense), 0.2);
}

TEST_P(NoSeams, LinearIsWithinFilteringPrecisionOfDense) {
    SeamCase c = GetParam();
    DenseVolume volume = convert(generate("rock", {45, 37, 29}), c.type, c.scale);
    Camera camera = Camera::orbit(volume.desc(), 35, 25, 1.9);
    RenderSettings s = settings(96, 80, Interpolation::Linear, "bone");
    Image bricked = renderBricked(volume, camera, s, c.brickSize, c.shuffle);
    Image dense = renderDense(volume, camera, s);
    test::ImageDiff d = test::compareImages(bricked, dense);
    if (d.maxAbs > 2.0)
        test::writeComparison("seams-linear-" + std::to_string(c.brickSize), bricked, dense);
    EXPECT_LE(d.maxAbs, 2.0);
    EXPECT_GE(d.psnr, 50.0);
    EXPECT_GT(test::coverage(dense), 0.2);
}

INSTANTIATE_TEST_SUITE_P(BrickSizes, NoSeams,
                         ::testing::Values(SeamCase{8, VoxelType::U8, 1.0, 0},
                                           SeamCase{16, VoxelType::U8, 1.0, 0},
                                           SeamCase{32, VoxelType::U8, 1.0, 0},
                                           SeamCase{16, VoxelType::U8, 1.0, 7},
                                           SeamCase{8, VoxelType::U16, 200.0, 3},
                                           SeamCase{16, VoxelType::I16, -100.0, 0},
                                           SeamCase{16, VoxelType::F32, 1.0 / 255.0, 5}),
                         [](const auto& tp) {
                             const SeamCase& c = tp.param;
                             return "B" + std::to_string(c.brickSize) + "_" +
                                    std::string(voxelTypeName(c.type)) +
                                    (c.shuffle ? "_shuffled" : "");
                         });

// ---- A linear ramp: trilinear sampling is exact, and no worse at brick faces -------------

struct ProbeResult {
    double maxNearFace = 0, maxInterior = 0;
    size_t nearFace = 0, interior = 0;
};

/// Samples the ray caster's own sampling function at many positions of a ramp volume
/// (value = x index) and compares with the analytic trilinear value.
ProbeResult probeRamp(bool dense, Interpolation interp, int brickSize) {
    glm::ivec3 dims(40, 13, 11);
    DenseVolume volume = generate("ramp", dims);
    std::vector<glm::vec4> probes;
    uint32_t h = 12345u;
    auto next = [&] {
        h = h * 1664525u + 1013904223u;
        return double(h >> 8) / double(1u << 24);
    };
    for (int k = 0; k < 8000; ++k)
        probes.emplace_back(float(next() * dims.x), float(next() * dims.y), float(next() * dims.z),
                            0.0f);
    for (int k = 0; k < 2000; ++k) {  // positions exactly on and just around brick faces
        float face = float(brickSize * (1 + k % ((dims.x - 1) / brickSize)));
        probes.emplace_back(face + float(k % 5 - 2) * 0.125f, float(next() * dims.y),
                            float(next() * dims.z), 0.0f);
    }
    shared::BrRenderParams p{};
    p.boxDims = glm::vec4(glm::vec3(dims), 1.0f);
    p.volumeDims = glm::ivec4(dims, 0);
    p.imageSize = glm::ivec4(1, 1,
                             interp == Interpolation::Nearest       ? BR_INTERP_NEAREST
                             : interp == Interpolation::LinearExact ? BR_INTERP_LINEAR_EXACT
                                                                    : BR_INTERP_LINEAR,
                             0);
    BrickedVolume bricked = brickVolume(volume, brickSize, 1);
    GpuBrickedVolume gpuBricked = uploadAll(bricked, {usesHardwareFilter(interp), 11});
    GpuDenseVolume gpuDense = uploadDense(volume, usesHardwareFilter(interp));
    if (dense) {
        gpuDense.texture.bindSampler(shared::BR_UNIT_ATLAS);
    } else {
        p.brick = glm::ivec4(brickSize, 1, brickSize + 2, 0);
        p.gridDims = glm::ivec4(bricked.layout.gridDims(), 0);
        p.atlasInvSize = glm::vec4(1.0f / glm::vec3(gpuBricked.pool->atlas().size()), 0.0f);
        gpuBricked.pool->atlas().bindSampler(shared::BR_UNIT_ATLAS);
        gpuBricked.pageTable->bind();
        gpuBricked.constants.bindSampler(shared::BR_UNIT_CONSTANTS);
    }
    gl::Buffer params(sizeof p, &p);
    params.bindUniform(shared::BR_BIND_PARAMS);
    test::runProbes(
        "test_sample_probe.comp", probes.data(), probes.size(), sizeof probes[0],
        {{"BR_DENSE", dense ? "1" : "0"}, {"BR_INTERP", std::to_string(p.imageSize.z)}});

    ProbeResult r;
    for (const glm::vec4& q : probes) {
        double expected = interp == Interpolation::Nearest
                              ? std::floor(double(q.x))
                              : std::clamp(double(q.x) - 0.5, 0.0, double(dims.x - 1));
        expected = std::min(expected, double(dims.x - 1));
        double error = std::abs(double(q.w) * 255.0 - expected);
        // Near a face: within one voxel of a brick boundary on any axis, where filtering reads the
        // apron.
        bool nearFace = false;
        for (int a = 0; a < 3; ++a) {
            double m = std::fmod(double(q[a]), double(brickSize));
            nearFace |=
                (m < 1.0 || m > brickSize - 1.0) && q[a] > 1.0f && q[a] < float(dims[a]) - 1.0f;
        }
        (nearFace ? r.maxNearFace : r.maxInterior) =
            std::max(nearFace ? r.maxNearFace : r.maxInterior, error);
        ++(nearFace ? r.nearFace : r.interior);
    }
    return r;
}

TEST_F(GlTest, RampHardwareFilteringErrorDoesNotGrowAtBrickFaces) {
    for (int brickSize : {8, 16}) {
        ProbeResult bricked = probeRamp(false, Interpolation::Linear, brickSize);
        ProbeResult dense = probeRamp(true, Interpolation::Linear, brickSize);
        ASSERT_GT(bricked.nearFace, 1000u);
        ASSERT_GT(bricked.interior, 1000u);
        // Hardware filtering keeps about 8 fractional bits of the weight (an error below 1/256
        // for this unit gradient), and llvmpipe also rounds a filtered R8 result to the format's
        // 1/255 steps (up to half a data unit more): that is the bound, at faces as inside.
        double bound = 0.5 + 1.0 / 256.0 + 1e-4;
        EXPECT_LE(bricked.maxInterior, bound) << brickSize;
        EXPECT_LE(dense.maxInterior, bound) << brickSize;
        // Not growing: at most one weight step (1/256) above the worst error inside bricks. A
        // missing or wrong apron would put whole data units of error here.
        EXPECT_LE(bricked.maxNearFace,
                  std::max(bricked.maxInterior, dense.maxInterior) + 1.0 / 256.0)
            << brickSize;
    }
}

TEST_F(GlTest, RampShaderTrilinearIsExactEverywhere) {
    for (int brickSize : {8, 16}) {
        ProbeResult bricked = probeRamp(false, Interpolation::LinearExact, brickSize);
        ProbeResult dense = probeRamp(true, Interpolation::LinearExact, brickSize);
        ASSERT_GT(bricked.nearFace, 1000u);
        // Float weights: the error is float rounding of values below 40.
        EXPECT_LE(bricked.maxNearFace, 1e-4) << brickSize;
        EXPECT_LE(bricked.maxInterior, 1e-4) << brickSize;
        EXPECT_LE(dense.maxInterior, 1e-4) << brickSize;
    }
}

TEST_F(GlTest, RampNearestIsExactEverywhere) {
    ProbeResult bricked = probeRamp(false, Interpolation::Nearest, 8);
    // Exact up to the unorm-to-float conversion (value / 255 in float).
    EXPECT_LE(bricked.maxNearFace, 1e-4);
    EXPECT_LE(bricked.maxInterior, 1e-4);
}

// ---- Page-table kinds -------------------------------------------------------------------

TEST_F(GlTest, EmptyBrickStandsForItsValueUnderABackgroundVisibleTf) {
    // The centre brick (16..31, apron 15..32) of a sphere is cleared to 0, the background: a
    // Constant brick. Marked Empty (as a sparse source's inactive brick is), it must draw exactly
    // as the Constant brick does, here under a function that makes the background visible.
    DenseVolume volume = generate("sphere", {40, 40, 40});
    for (int z = 15; z <= 32; ++z)
        for (int y = 15; y <= 32; ++y)
            for (int x = 15; x <= 32; ++x) volume.at(x, y, z) = 0.0f;
    BrickedVolume bricked = brickVolume(volume, 16, 1);
    size_t centre = bricked.layout.brickIndex({1, 1, 1});
    ASSERT_EQ(bricked.bricks[centre].kind, BrickKind::Constant);
    ASSERT_EQ(bricked.bricks[centre].constant, 0.0f);
    RenderSettings s = settings(63, 63, Interpolation::Linear, "points:0,0.03;0.3,0;1,0.08");
    for (SkipMethod method : {SkipMethod::None, SkipMethod::Chebyshev}) {
        s.method = method;
        Camera camera = Camera::orbit(volume.desc(), 20, 15, 2.0);
        GpuSkipMaps maps(ShaderLibrary(), computeRegionMinMax(bricked, 8),
                         bricked.layout.gridDims(), 16);
        Image constant = raycaster().render(uploadAll(bricked), &maps, camera, s);
        BrickedVolume withEmpty = bricked;
        withEmpty.bricks[centre].kind = BrickKind::Empty;
        GpuSkipMaps emptyMaps(ShaderLibrary(), computeRegionMinMax(withEmpty, 8),
                              withEmpty.layout.gridDims(), 16);
        GpuBrickedVolume gpu = uploadAll(withEmpty);
        EXPECT_EQ(gpu.emptyBricks, 1);
        Image empty = raycaster().render(gpu, &emptyMaps, camera, s);
        EXPECT_EQ(test::compareImages(empty, constant).maxAbs, 0.0) << skipMethodName(method);
        test::ImageDiff d = test::compareImages(empty, renderReference(volume, camera, s));
        EXPECT_GE(d.psnr, 40.0);
        EXPECT_LE(d.fractionOver, 0.01);
        EXPECT_GT(test::coverage(empty), 0.5);  // the background fills the box
    }
    // Under a function that leaves the background invisible, the Empty brick is still skipped
    // (the old test's "its samples are never taken"), losslessly: chebyshev takes far fewer
    // samples than none and draws the same image, which still shows the sphere with its hole.
    BrickedVolume withEmpty = bricked;
    withEmpty.bricks[centre].kind = BrickKind::Empty;
    GpuSkipMaps maps(ShaderLibrary(), computeRegionMinMax(withEmpty, 8),
                     withEmpty.layout.gridDims(), 16);
    GpuBrickedVolume gpu = uploadAll(withEmpty);
    RenderSettings faint = settings(63, 63, Interpolation::Linear, "points:0,0;0.5,0;1,0.08");
    Camera camera = Camera::orbit(volume.desc(), 20, 15, 2.0);
    RenderStats noneStats, chebStats;
    faint.method = SkipMethod::None;
    Image none = raycaster().render(gpu, &maps, camera, faint, &noneStats);
    faint.method = SkipMethod::Chebyshev;
    Image cheb = raycaster().render(gpu, &maps, camera, faint, &chebStats);
    EXPECT_EQ(test::compareImages(cheb, none).differing, 0u);
    EXPECT_LT(chebStats.samples + 1000, noneStats.samples);
    EXPECT_GT(test::coverage(none), 0.1);
    test::ImageDiff d = test::compareImages(none, renderReference(volume, camera, faint));
    EXPECT_GE(d.psnr, 40.0);
    EXPECT_LE(d.fractionOver, 0.01);
}

TEST_F(GlTest, ConstantBrickIsDrawnWithItsValue) {
    // Voxels 15..32 hold 200: brick (1,1,1) of size 16 with its one-voxel apron is constant.
    DenseVolume volume(glm::ivec3(48), VoxelType::U8);
    for (int z = 15; z <= 32; ++z)
        for (int y = 15; y <= 32; ++y)
            for (int x = 15; x <= 32; ++x) volume.at(x, y, z) = 200.0f;
    volume.desc().valueMax = 255.0;
    BrickedVolume bricked = brickVolume(volume, 16, 1);
    ASSERT_EQ(bricked.bricks[bricked.layout.brickIndex({1, 1, 1})].kind, BrickKind::Constant);
    ASSERT_EQ(bricked.bricks[bricked.layout.brickIndex({0, 1, 1})].kind, BrickKind::Data);

    RenderSettings s = settings(63, 63, Interpolation::Nearest, "ramp:0.5:1@0,255");
    Camera camera =
        Camera::orbit(volume.desc(), 0, 0, 2.0);  // eye on the +x axis through the centre
    Image gpu = raycaster().render(uploadAll(bricked, {false, 0}), camera, s);
    Image ref = renderReference(volume, camera, s);
    test::ImageDiff d = test::compareImages(gpu, ref);
    EXPECT_GE(d.psnr, 45.0);

    // The centre ray runs along -x through the block x in [15, 33): every sample there has value
    // 200, so the pixel's colour is exactly the transfer function's colour at 200 and its alpha
    // is 1 - (1 - a)^N for the N lattice samples inside the block.
    std::vector<glm::vec4> table = s.transferFunction.sampleTable();
    double x = 200.0 / 255.0 * (TransferFunction::kTableSize - 1);
    int i = int(x);
    glm::dvec4 e = glm::mix(glm::dvec4(table[size_t(i)]), glm::dvec4(table[size_t(i) + 1]), x - i);
    double a = 1.0 - std::pow(1.0 - e.a, s.stepVoxels);
    double eyeX = camera.eye.x, dt = s.stepVoxels;
    int n = 0;
    for (int k = 0; k * dt < eyeX; ++k) n += (eyeX - k * dt >= 15.0 && eyeX - k * dt < 33.0);
    EXPECT_EQ(n, 36);
    glm::vec4 centre = gpu.at(31, 31);
    EXPECT_NEAR(centre.a, 1.0 - std::pow(1.0 - a, n), 1e-4);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(centre[ch] / centre.a, e[ch], 1e-4) << ch;
    EXPECT_GT(centre.a, 0.5);
}

}  // namespace
}  // namespace brickray
