// Empty-space skipping is lossless: every method but voxel-classified gives images bit-identical
// to method none, in every mode, on many volumes, cameras and transfer functions, and where
// methods usually fail. Voxel-classified loses a band-pass interface that min/max keeps. The
// isosurface of an analytic sphere lands where geometry says, seen from inside and outside.
#include <cmath>
#include <limits>

#include <brickray/bricking/bricker.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>
#include <brickray/raycast/streaming_render.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::Scene;

const SkipMethod kLossless[] = {SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                                SkipMethod::ChebyshevAniso};

RenderSettings baseSettings(int w, int h, const std::string& tf, RenderMode mode,
                            double iso = 0.0) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.stepVoxels = 0.5;
    s.transferFunction = TransferFunction::parse(tf);
    s.mode = mode;
    s.isoValue = iso;
    s.regionSize = 8;
    return s;
}

/// Renders with method none and every lossless method; expects bit-identical images (and depth
/// for iso). Returns the samples of none and of chebyshev.
std::pair<uint64_t, uint64_t> expectLossless(Scene& scene, const Camera& camera, RenderSettings s,
                                             const std::string& what, double minCoverage = 0.0) {
    s.method = SkipMethod::None;
    RenderStats noneStats;
    std::vector<float> noneDepth;
    Image none = scene.render(camera, s, &noneStats, &noneDepth);
    EXPECT_GE(test::coverage(none), minCoverage) << what;
    uint64_t chebyshevSamples = 0;
    for (SkipMethod m : kLossless) {
        s.method = m;
        RenderStats stats;
        std::vector<float> depth;
        Image img = scene.render(camera, s, &stats, &depth);
        test::ImageDiff d = test::compareImages(img, none);
        if (d.differing)
            test::writeComparison("lossless-" + what + "-" + std::string(skipMethodName(m)), img,
                                  none);
        EXPECT_EQ(d.differing, 0u)
            << what << " method " << skipMethodName(m) << " max " << d.maxAbs;
        if (s.mode == RenderMode::Iso) {
            EXPECT_EQ(depth, noneDepth) << what << " " << skipMethodName(m);
        }
        EXPECT_LE(stats.samples, noneStats.samples) << what << " " << skipMethodName(m);
        if (m == SkipMethod::Chebyshev) chebyshevSamples = stats.samples;
    }
    return {noneStats.samples, chebyshevSamples};
}

struct CameraCase {
    const char* name;
    double az, el, dist;
};
const CameraCase kCameras[] = {{"oblique", 30, 20, 2.2}, {"axis-x", 0, 0, 2.0},
                               {"axis-z", 0, 90, 2.0},   {"inside", 15, 10, 0.2},
                               {"below", 200, -55, 1.8}, {"back", 135, 5, 1.6}};

class Lossless : public GlTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(Lossless, EveryMethodEqualsNoneInEveryMode) {
    std::string name = GetParam();
    Scene scene(generate(name, {45, 38, 33}), 16, 8);
    uint64_t none = 0, chebyshev = 0;
    for (const CameraCase& c : kCameras) {
        Camera camera = Camera::orbit(scene.volume.desc(), c.az, c.el, c.dist);
        std::string what = name + "-" + c.name;
        // Three transfer functions, one a narrow band-pass that selects a thin interface.
        for (const char* tf : {"default", "vessels", "band:0.45:0.5"}) {
            auto [n, ch] = expectLossless(scene, camera, baseSettings(47, 41, tf, RenderMode::Dvr),
                                          what + "-" + tf);
            none += n, chebyshev += ch;
        }
        for (double iso : {60.0, 150.0, 210.0})
            expectLossless(scene, camera, baseSettings(47, 41, "bone", RenderMode::Iso, iso),
                           what + "-iso" + std::to_string(int(iso)));
        expectLossless(scene, camera, baseSettings(47, 41, "default", RenderMode::Mip),
                       what + "-mip");
    }
    EXPECT_LT(chebyshev, none) << "skipping never skipped anything";
}

INSTANTIATE_TEST_SUITE_P(Volumes, Lossless,
                         ::testing::Values("shell", "rock", "vessels", "sphere"));

TEST_F(GlTest, RegionsCoarserThanABrickAreLossless) {
    // R = 2B and 4B: a brick is occupied iff the region holding it is; every lossless method
    // still gives none's image and depth. Dims that neither B nor R divides.
    const int B = 8;
    for (const char* name : {"vessels", "shell"}) {
        Scene scene(generate(name, {45, 38, 33}), B, B);
        for (int R : {2 * B, 4 * B}) {
            uint64_t none = 0, chebyshev = 0;
            scene.maps = std::make_unique<GpuSkipMaps>(
                ShaderLibrary(), coarsenRegionGrid(computeRegionMinMax(scene.bricked, B), R),
                scene.bricked.layout.gridDims(), B);
            ASSERT_EQ(scene.maps->regionSize(), R);
            for (const CameraCase& c : {kCameras[0], kCameras[3], kCameras[4]}) {
                Camera camera = Camera::orbit(scene.volume.desc(), c.az, c.el, c.dist);
                std::string what = std::string(name) + "-R" + std::to_string(R) + "-" + c.name;
                RenderSettings dvr = baseSettings(47, 41, "vessels", RenderMode::Dvr);
                RenderSettings iso = baseSettings(47, 41, "bone", RenderMode::Iso, 150.0);
                RenderSettings mip = baseSettings(47, 41, "default", RenderMode::Mip);
                for (RenderSettings* s : {&dvr, &iso, &mip}) s->regionSize = R;
                auto [n, ch] = expectLossless(scene, camera, dvr, what + "-dvr", 0.05);
                none += n, chebyshev += ch;
                expectLossless(scene, camera, iso, what + "-iso");
                expectLossless(scene, camera, mip, what + "-mip");
            }
            EXPECT_LT(chebyshev, none) << name << " R " << R << ": nothing skipped";
        }
    }
}

TEST_F(GlTest, SkippingTakesFarFewerSamplesOnASparseVolume) {
    Scene scene(generate("vessels", {96, 96, 96}), 32, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    RenderSettings s = baseSettings(64, 64, "vessels", RenderMode::Dvr);
    s.countEmptySamples = true;
    RenderStats none, cheb;
    s.method = SkipMethod::None;
    scene.render(camera, s, &none);
    s.method = SkipMethod::Chebyshev;
    scene.render(camera, s, &cheb);
    EXPECT_LT(cheb.samples * 2,
              none.samples);  // 2.5x here; the benchmark's sparse volume shows more
    EXPECT_LT(double(cheb.samplesEmpty), 0.05 * double(cheb.samples));
    EXPECT_GT(cheb.leaps, 0u);
    EXPECT_GT(cheb.mapReads, 0u);
    EXPECT_GT(none.samplesEmpty, none.samples / 2);
}

// ---- Voxel classification loses what interpolation makes -------------------------------

TEST_F(GlTest, VoxelClassifiedLosesABandPassInterfaceThatMinMaxKeeps) {
    // A hard step from 0 to 255: no voxel lies in [100, 150], but every ray crossing the step
    // interpolates through it, so a band-pass transfer function shows a thin interface.
    DenseVolume volume(glm::ivec3(40), VoxelType::U8);
    for (int z = 10; z < 30; ++z)
        for (int y = 10; y < 30; ++y)
            for (int x = 10; x < 30; ++x) volume.at(x, y, z) = 255.0f;
    volume.desc().valueMax = 255.0;
    Scene scene(std::move(volume), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 25, 2.0);
    RenderSettings s = baseSettings(48, 48, "band:0.4:0.6@0,255", RenderMode::Dvr);
    s.method = SkipMethod::None;
    Image none = scene.render(camera, s);
    s.method = SkipMethod::Chebyshev;
    Image minMax = scene.render(camera, s);
    s.method = SkipMethod::VoxelClassified;
    Image voxel = scene.render(camera, s);
    EXPECT_GT(test::coverage(none), 0.1);
    EXPECT_EQ(test::compareImages(minMax, none).differing, 0u);
    EXPECT_LT(test::coverage(voxel), 0.01) << "voxel classification should have lost the interface";
    // A transfer function that some voxels do reach keeps voxel-classified close to none.
    s.transferFunction = TransferFunction::parse("ramp:0.5:1@0,255");
    s.method = SkipMethod::None;
    Image noneRamp = scene.render(camera, s);
    s.method = SkipMethod::VoxelClassified;
    EXPECT_GE(test::compareImages(scene.render(camera, s), noneRamp).psnr, 30.0);
}

// ---- Where methods fail -----------------------------------------------------------------

Camera lookAlong(const VolumeDesc& v, glm::dvec3 dir, glm::dvec3 up, double fov = 20.0) {
    Camera c;
    c.center = v.center();
    c.eye = c.center - dir * (2.0 * glm::length(v.extent()));
    c.up = up;
    c.fovDegrees = fov;
    return c;
}

TEST_F(GlTest, RaysAlongEachAxis) {
    Scene scene(generate("shell", {41, 35, 29}), 16, 8);
    const glm::dvec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (glm::dvec3 a : axes) {
        glm::dvec3 up = std::abs(a.z) > 0.5 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
        // An odd image: the centre ray is exactly axis-parallel (two infinite inverse components).
        expectLossless(scene, lookAlong(scene.volume.desc(), a, up),
                       baseSettings(33, 33, "default", RenderMode::Dvr), "axis", 0.05);
        expectLossless(scene, lookAlong(scene.volume.desc(), a, up),
                       baseSettings(33, 33, "bone", RenderMode::Iso, 150.0), "axis-iso");
    }
}

TEST_F(GlTest, CameraInsideTheVolumeAndInsideAnEmptyRegion) {
    Scene scene(generate("vessels", {64, 64, 64}), 16, 8);
    RenderSettings s = baseSettings(40, 40, "vessels", RenderMode::Dvr);
    // The vessel tree leaves large empty regions; the corner near the origin is one.
    ASSERT_EQ(scene.maps->regionDims(), glm::ivec3(8));
    Camera inEmpty;
    inEmpty.eye = {3.0, 3.0, 60.0};
    inEmpty.center = {32, 32, 32};
    inEmpty.up = {0, 0, 1};
    inEmpty.fovDegrees = 70;
    expectLossless(scene, inEmpty, s, "eye-in-empty-region");
    expectLossless(scene, Camera::orbit(scene.volume.desc(), 70, 30, 0.3), s, "eye-inside");
}

TEST_F(GlTest, GrazingRaysAlongBrickAndRegionFaces) {
    Scene scene(generate("rock", {48, 48, 48}), 16, 8);
    RenderSettings s = baseSettings(33, 33, "bone", RenderMode::Dvr);
    // The centre column of pixels runs in the plane x = 16 (a brick face), then x = 8 (a region
    // face), with d.x exactly 0.
    for (double x : {16.0, 8.0, 0.0, 48.0}) {
        Camera c;
        c.eye = {x, -60.0, 24.0};
        c.center = {x, 24.0, 24.0};
        c.up = {0, 0, 1};
        c.fovDegrees = 40;
        expectLossless(scene, c, s, "grazing-x" + std::to_string(int(x)));
    }
}

TEST_F(GlTest, DegenerateAndUnusualVolumes) {
    struct Case {
        const char* name;
        glm::ivec3 dims;
        glm::dvec3 spacing;
    };
    for (Case c : {Case{"flat", {40, 1, 30}, {1, 1, 1}}, Case{"line", {1, 1, 50}, {1, 1, 1}},
                   Case{"anisotropic", {40, 40, 12}, {0.5, 0.5, 5.0}}}) {
        DenseVolume v = generate("shell", c.dims);
        v.desc().spacing = c.spacing;
        Scene scene(std::move(v), 16, 8);
        for (const CameraCase& cam : {kCameras[0], kCameras[2], kCameras[3]})
            expectLossless(scene, Camera::orbit(scene.volume.desc(), cam.az, cam.el, cam.dist),
                           baseSettings(31, 29, "default", RenderMode::Dvr),
                           std::string(c.name) + "-" + cam.name);
    }
}

TEST_F(GlTest, VolumeLongerThan255Regions) {
    // 2100 voxels along z at R = 8: 263 regions, beyond what an 8-bit distance can span.
    DenseVolume v = generate("vessels", {8, 8, 2100});
    Scene scene(std::move(v), 32, 8);
    ASSERT_GT(scene.maps->regionDims().z, 255);
    Camera along;
    along.eye = {4.0, 4.0, -50.0};
    along.center = {4.0, 4.0, 1050.0};
    along.up = {0, 1, 0};
    along.fovDegrees = 3;
    expectLossless(scene, along, baseSettings(17, 17, "vessels", RenderMode::Dvr), "long");
    expectLossless(scene, Camera::orbit(scene.volume.desc(), 10, 10, 0.6),
                   baseSettings(17, 17, "vessels", RenderMode::Dvr), "long-side");
}

TEST_F(GlTest, NanVoxelsAndExtremeTransferFunctions) {
    DenseVolume v = generate("rock", {40, 36, 32});
    for (float& x : v.values()) x /= 255.0f;
    v.desc().type = VoxelType::F32;
    v.desc().valueMax = 1.0;
    for (size_t i = 0; i < v.values().size(); i += 97) v.values()[i] = std::nanf("");
    Scene scene(std::move(v), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.0);
    expectLossless(scene, camera, baseSettings(31, 31, "bone", RenderMode::Dvr), "nan", 0.1);
    expectLossless(scene, camera, baseSettings(31, 31, "bone", RenderMode::Mip), "nan-mip");
    expectLossless(scene, camera, baseSettings(31, 31, "bone", RenderMode::Iso, 0.6), "nan-iso");
    expectLossless(scene, camera, baseSettings(31, 31, "points:0,0;1,0", RenderMode::Dvr),
                   "transparent");
    RenderSettings opaque = baseSettings(31, 31, "points:0,1;1,1", RenderMode::Dvr);
    expectLossless(scene, camera, opaque, "opaque", 0.3);
    RenderSettings transparent = baseSettings(31, 31, "points:0,0;1,0", RenderMode::Dvr);
    transparent.method = SkipMethod::Chebyshev;
    RenderStats stats;
    Image nothing = scene.render(camera, transparent, &stats);
    EXPECT_EQ(test::coverage(nothing, 0.0f), 0.0);
    EXPECT_EQ(stats.samples, 0u) << "a fully transparent function leaves nothing to sample";
}

// ---- Isosurface of an analytic sphere ---------------------------------------------------
//
// v = R - |p - c| sampled at the voxel centres of an f32 volume, c a voxel centre, R = 13. The
// trilinear interpolant limits the depth, not the refinement (12 bisections of a 0.5-voxel step
// land within 6e-5 voxel of the interpolant's exact root): interpolating the convex |p - c|
// overestimates it by up to sum_i (1 - n_i^2) / (8R) = 1/(4R) = 0.019 voxel, so the surface the
// ray caster sees lies inside the sphere by delta <= 0.02 voxel. At incidence theta that moves
// the depth by delta / cos(theta), and a ray that grazes the seen surface where delta is largest
// meets the true sphere sqrt(2 R delta) ~ 0.7 voxel earlier, whatever R is. A ray eps inside
// that tangent errs by sqrt(2R (delta + eps)) - sqrt(2R eps) > 0.05 voxel while eps < 200 R
// delta^2 (12.5 / R voxel): a ring around the silhouette holding about 80 / p^2 rays at a pixel
// spacing of p voxels, for any R. Seen from outside (101 x 101 below, p = 0.48) 240 of 2877 hit
// pixels are off by more than 0.05 voxel, worst 0.47 voxel at 87.5 degrees. So depth along the
// ray is held to 0.05 voxel at every pixel of six 90-degree views from the sphere's centre, where
// every ray meets the surface head-on (measured worst 0.0192 voxel); from outside, at every hit
// pixel the hit point lies within 0.05 voxel of the sphere (measured 0.0192), and the depth
// within 0.05 voxel where the ray meets the surface within 60 degrees of the normal (0.033).

/// The sphere volume and the analytic depth of its surface along a ray.
struct AnalyticSphere {
    static constexpr int kDims = 41;
    static constexpr double kRadius = 13.0;
    const glm::dvec3 centre{20.5};  ///< a voxel centre

    DenseVolume volume() const {
        DenseVolume v(glm::ivec3(kDims), VoxelType::F32);
        for (int z = 0; z < kDims; ++z)
            for (int y = 0; y < kDims; ++y)
                for (int x = 0; x < kDims; ++x)
                    v.at(x, y, z) =
                        float(kRadius - glm::length(glm::dvec3(x, y, z) + 0.5 - centre));
        v.updateValueRange();
        return v;
    }
    /// First t >= 0 where eye + t d (d a unit vector) meets the sphere; NaN when it misses.
    /// cosIncidence: |cos| of the angle between the ray and the normal there.
    double depth(const glm::dvec3& eye, const glm::dvec3& d, double* cosIncidence = nullptr) const {
        glm::dvec3 oc = eye - centre;
        double b = glm::dot(oc, d), disc = b * b - (glm::dot(oc, oc) - kRadius * kRadius);
        if (disc < 0.0) return std::nan("");
        if (cosIncidence) *cosIncidence = std::sqrt(disc) / kRadius;
        double near = -b - std::sqrt(disc);
        return near >= 0.0 ? near : -b + std::sqrt(disc);
    }
};

RenderSettings sphereSettings(int size, SkipMethod method) {
    RenderSettings s = baseSettings(size, size, "default", RenderMode::Iso, 0.0);
    s.interpolation = Interpolation::LinearExact;
    s.method = method;
    return s;
}

TEST_F(GlTest, IsosurfaceDepthOfAnAnalyticSphereFromItsCentre) {
    const AnalyticSphere sphere;
    Scene scene(sphere.volume(), 16, 8, false);
    const int size = 101;  // odd: the centre pixel looks exactly along an axis
    const glm::dvec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (SkipMethod m : {SkipMethod::None, SkipMethod::Chebyshev}) {
        double worst = 0.0;
        for (const glm::dvec3& axis : axes) {
            Camera camera;
            camera.eye = sphere.centre;
            camera.center = sphere.centre + axis;
            camera.up = axis.z != 0.0 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
            camera.fovDegrees = 90.0;  // six views see the whole sphere
            std::vector<float> depth;
            Image image = scene.render(camera, sphereSettings(size, m), nullptr, &depth);
            // The centre ray runs along a line of voxel centres, where trilinear is exact.
            EXPECT_NEAR(depth[size_t(size / 2) * size + size / 2], AnalyticSphere::kRadius, 1e-3)
                << skipMethodName(m) << " towards " << axis.x << "," << axis.y << "," << axis.z;
            for (int y = 0; y < size; ++y)
                for (int x = 0; x < size; ++x) {
                    float got = depth[size_t(y) * size + size_t(x)];
                    ASSERT_TRUE(std::isfinite(got))
                        << "every ray from inside meets the sphere: " << x << "," << y;
                    double expected =
                        sphere.depth(camera.eye, camera.rayDirection(x, y, size, size));
                    worst = std::max(worst, std::abs(double(got) - expected));
                    EXPECT_NEAR(image.at(x, y).a, 1.0f, 1e-6);
                }
        }
        EXPECT_LE(worst, 0.05) << skipMethodName(m);
    }
}

TEST_F(GlTest, IsosurfaceDepthOfAnAnalyticSphereFromOutside) {
    const AnalyticSphere sphere;
    Scene scene(sphere.volume(), 16, 8, false);
    Camera camera = Camera::orbit(scene.volume.desc(), 0, 0, 2.0);  // centre ray exactly along -x
    const int size = 101;
    for (SkipMethod m : {SkipMethod::None, SkipMethod::Chebyshev}) {
        std::vector<float> depth;
        Image image = scene.render(camera, sphereSettings(size, m), nullptr, &depth);
        double expectedCentre = camera.eye.x - (sphere.centre.x + AnalyticSphere::kRadius);
        EXPECT_NEAR(depth[size_t(size / 2) * size + size / 2], expectedCentre, 1e-3)
            << skipMethodName(m);
        size_t hits = 0;
        double worstSurface = 0.0, worstDepth = 0.0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                float got = depth[size_t(y) * size + size_t(x)];
                glm::dvec3 d = camera.rayDirection(x, y, size, size);
                double cosIncidence = 0.0, expected = sphere.depth(camera.eye, d, &cosIncidence);
                // A ray that meets the sphere clearly (its chord's half-length R cos > 0.7 voxel,
                // well beyond the 0.02-voxel field error) must be hit.
                double halfChord = AnalyticSphere::kRadius * cosIncidence;
                if (std::isfinite(expected) && halfChord * halfChord >= 0.5) {
                    ASSERT_TRUE(std::isfinite(got)) << "missed a clear hit at " << x << "," << y;
                }
                if (!std::isfinite(got)) continue;
                ++hits;
                // The seen surface lies inside the sphere: a ray the sphere misses is never hit.
                ASSERT_TRUE(std::isfinite(expected))
                    << "hit outside the sphere at " << x << "," << y;
                glm::dvec3 p = camera.eye + double(got) * d;
                worstSurface = std::max(worstSurface, std::abs(glm::length(p - sphere.centre) -
                                                               AnalyticSphere::kRadius));
                if (cosIncidence >= 0.5)
                    worstDepth = std::max(worstDepth, std::abs(double(got) - expected));
                EXPECT_NEAR(image.at(x, y).a, 1.0f, 1e-6);
            }
        EXPECT_GT(hits, 1000u);
        EXPECT_LE(worstSurface, 0.05) << skipMethodName(m);
        EXPECT_LE(worstDepth, 0.05) << skipMethodName(m);
    }
}

TEST_F(GlTest, IsoAndMipMatchTheReferenceRenderer) {
    Scene scene(generate("shell", {48, 44, 40}), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 40, 25, 2.0);
    for (RenderMode mode : {RenderMode::Iso, RenderMode::Mip}) {
        RenderSettings s = baseSettings(63, 57, "bone", mode, 150.0);
        s.interpolation = Interpolation::LinearExact;
        s.method = SkipMethod::Chebyshev;
        Image gpu = scene.render(camera, s);
        Image ref = renderReference(scene.volume, camera, s);
        test::ImageDiff d = test::compareImages(gpu, ref);
        if (d.psnr < 35)
            test::writeComparison(mode == RenderMode::Iso ? "iso-vs-ref" : "mip-vs-ref", gpu, ref);
        EXPECT_GE(d.psnr, 35.0) << int(mode);
        EXPECT_LE(d.fractionOver, 0.02) << int(mode);
        EXPECT_GT(test::coverage(gpu), 0.2) << int(mode);
    }
}

TEST_F(GlTest, AnIsosurfaceNeverPairsSamplesAcrossNaNVoxels) {
    // Half the volume steps from 0 to 1 across a gap of NaN voxels (no data), whose regions are
    // empty; the other half steps at x = 24 with no gap. Method none used to pair the last
    // sample before the gap with the first after it and draw a "crossing" inside the gap, where
    // a skipping method re-reads the NaN before its landing point and draws nothing: not
    // lossless. A NaN now ends the pair for every method, as it ends a pre-integrated segment.
    DenseVolume v({48, 48, 48}, VoxelType::F32);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int z = 0; z < 48; ++z)
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x)
                v.at(x, y, z) = y < 24 ? (x < 16 ? 0.0f : x < 32 ? nan : 1.0f) : float(x >= 24);
    v.updateValueRange();
    Scene scene(std::move(v), 16, 8);
    for (const CameraCase& c : {kCameras[1], kCameras[0]}) {
        Camera camera = Camera::orbit(scene.volume.desc(), c.az, c.el, c.dist);
        RenderSettings s = baseSettings(47, 41, "bone", RenderMode::Iso, 0.5);
        expectLossless(scene, camera, s, std::string("nan-gap-") + c.name, 0.05);
    }
}

}  // namespace
}  // namespace brickray
