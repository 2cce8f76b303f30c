// Oriented volumes through the renderers (VolumeDesc::direction; boxCameraBasis): a turned
// volume is drawn as the axis-aligned one seen through the inversely turned camera, and, an
// oracle that shares no code with the renderer, as the axis-aligned volume whose voxels were
// turned by hand (a quarter turn and a mirror, which permute voxels exactly); the GPU and the
// CPU reference agree on a turned volume; and the direction reaches the renderer from a .brk.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/core/camera.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::GlTest;

/// The rock generator with uneven spacing and an origin away from zero.
DenseVolume rock() {
    DenseVolume v = test::generate("rock", {40, 34, 28});
    v.desc().spacing = {1.0, 1.25, 0.8};
    v.desc().origin = {3.0, -2.0, 5.0};
    return v;
}

RenderSettings settings(Interpolation interp) {
    RenderSettings s;
    s.width = 96, s.height = 80;
    s.stepVoxels = 0.5;
    s.transferFunction = TransferFunction::parse("bone");
    s.interpolation = interp;
    s.method = SkipMethod::Chebyshev;
    return s;
}

Image gpu(const DenseVolume& v, const Camera& c, const RenderSettings& s) {
    test::Scene scene(v, 16, s.regionSize, usesHardwareFilter(s.interpolation));
    return scene.render(c, s);
}

/// A volume of dims `dims` whose voxel p holds v's voxel at(p), with v's description.
DenseVolume remapped(const DenseVolume& v, glm::ivec3 dims,
                     const std::function<glm::ivec3(glm::ivec3)>& at) {
    DenseVolume out(dims, v.desc().type);
    VolumeDesc d = v.desc();
    d.dims = dims;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                glm::ivec3 p = at({x, y, z});
                out.at(x, y, z) = v.at(p.x, p.y, p.z);
            }
    out.desc() = d;
    return out;
}

/// The camera turned by the inverse of `r` about `pivot`.
Camera inverselyTurned(const Camera& c, const glm::dmat3& r, glm::dvec3 pivot) {
    Camera t = c;
    glm::dmat3 inverse = glm::transpose(r);
    t.eye = pivot + inverse * (c.eye - pivot);
    t.center = pivot + inverse * (c.center - pivot);
    t.up = inverse * c.up;
    return t;
}

TEST_F(GlTest, ATurnedVolumeIsTheAlignedOneSeenThroughTheInverselyTurnedCamera) {
    DenseVolume aligned = rock();
    DenseVolume turned = aligned;
    const glm::dmat3 r = test::rotationAbout(0, 20.0) * test::rotationAbout(2, 30.0);
    turned.desc().direction = r;
    Camera camera = Camera::orbit(turned.desc(), 35, 25, 2.2);
    RenderSettings s = settings(Interpolation::LinearExact);
    Image a = gpu(turned, camera, s);
    Image b = gpu(aligned, inverselyTurned(camera, r, aligned.desc().origin), s);
    Image ignored = gpu(aligned, camera, s);  // what a renderer that drops the turn draws
    test::ImageDiff same = test::compareImages(a, b), differs = test::compareImages(a, ignored);
    if (same.psnr < 60.0 || std::getenv("BRICKRAY_TEST_IMAGES"))
        test::writeComparison("turned-vs-camera", a, ignored);
    EXPECT_GE(same.psnr, 60.0);
    EXPECT_LT(differs.psnr, 30.0) << "the turn does not change the image";
    EXPECT_GT(test::coverage(a), 0.1);
}

// A quarter turn about z (x to +y, y to -x) and a mirror in x, drawn from the voxels turned
// by hand into an axis-aligned volume that covers the same world box.
TEST_F(GlTest, ATurnedVolumeIsTheAlignedVolumeOfTheTurnedVoxels) {
    DenseVolume v = rock();
    const glm::ivec3 n = v.dims();
    const glm::dvec3 s = v.desc().spacing, o = v.desc().origin;
    struct Case {
        const char* name;
        glm::dmat3 direction;
        DenseVolume byHand;
    };
    DenseVolume quarter = remapped(
        v, {n.y, n.x, n.z}, [&](glm::ivec3 p) { return glm::ivec3(p.y, n.y - 1 - p.x, p.z); });
    quarter.desc().spacing = {s.y, s.x, s.z};
    quarter.desc().origin = o - glm::dvec3(n.y * s.y, 0, 0);
    DenseVolume mirror =
        remapped(v, n, [&](glm::ivec3 p) { return glm::ivec3(n.x - 1 - p.x, p.y, p.z); });
    mirror.desc().origin = o - glm::dvec3(n.x * s.x, 0, 0);
    Case cases[] = {{"quarter", glm::dmat3(0, 1, 0, -1, 0, 0, 0, 0, 1), std::move(quarter)},
                    {"mirror", glm::dmat3(-1, 0, 0, 0, 1, 0, 0, 0, 1), std::move(mirror)}};
    for (Case& c : cases) {
        SCOPED_TRACE(c.name);
        DenseVolume turned = v;
        turned.desc().direction = c.direction;
        EXPECT_NEAR(glm::length(turned.desc().center() - c.byHand.desc().center()), 0.0, 1e-12);
        Camera camera = Camera::orbit(turned.desc(), 35, 25, 2.2);
        RenderSettings rs = settings(Interpolation::LinearExact);
        Image a = gpu(turned, camera, rs), b = gpu(c.byHand, camera, rs);
        test::ImageDiff d = test::compareImages(a, b);
        if (d.psnr < 50.0) test::writeComparison(std::string("by-hand-") + c.name, a, b);
        EXPECT_GE(d.psnr, 50.0);
        Image ra = renderReference(turned, camera, rs), rb = renderReference(c.byHand, camera, rs);
        EXPECT_GE(test::compareImages(ra, rb).psnr, 50.0) << "CPU reference";
        EXPECT_GT(test::coverage(a), 0.1);
        // And the untouched volume is another picture.
        EXPECT_LT(test::compareImages(a, gpu(v, camera, rs)).psnr, 30.0);
    }
}

TEST_F(GlTest, GpuAndReferenceAgreeOnATurnedVolume) {
    DenseVolume v = rock();
    v.desc().direction = glm::dmat3(-1, 0, 0, 0, 1, 0, 0, 0, 1) * test::rotationAbout(1, 40.0);
    Camera camera = Camera::orbit(v.desc(), -50, 15, 2.4);
    RenderSettings s = settings(Interpolation::Linear);
    Image a = gpu(v, camera, s), b = renderReference(v, camera, s);
    test::ImageDiff d = test::compareImages(a, b);
    if (d.psnr < 40.0) test::writeComparison("turned-gpu-vs-ref", a, b);
    EXPECT_GE(d.psnr, 40.0);
    EXPECT_LE(d.fractionOver, 0.01);
}

/// A DenseVolume read slab by slab, for the bricking tool.
class MemorySource final : public VolumeSource {
  public:
    explicit MemorySource(const DenseVolume& v) : v_(v) {}
    VolumeDesc desc() const override { return v_.desc(); }
    void readSlab(int z0, int count, float* values, uint8_t*) override {
        const size_t plane = size_t(v_.dims().x) * size_t(v_.dims().y);
        std::copy_n(v_.values().data() + size_t(z0) * plane, size_t(count) * plane, values);
    }

  private:
    const DenseVolume& v_;
};

TEST_F(GlTest, TheDirectionReachesTheRendererThroughABrkFile) {
    DenseVolume v = rock();
    v.desc().direction = test::rotationAbout(2, 30.0);
    std::string path = test::outputDir() + "/orientation-turned.brk";
    BrickingOptions o;
    o.brickSize = 8, o.overwrite = true;
    MemorySource source(v);
    brickVolumeToFile(source, path, o);
    BrkFile file(path);
    ASSERT_EQ(file.desc(0).direction, v.desc().direction);
    Camera camera = Camera::orbit(v.desc(), 35, 25, 2.2);
    RenderSettings s = settings(Interpolation::Nearest);
    s.method = SkipMethod::None;
    // The file measures the value range; the generator states a nominal one: fix the TF's.
    s.transferFunction.rangeLo = v.desc().valueMin, s.transferFunction.rangeHi = v.desc().valueMax;
    BrickedVolume bricked = file.readBrickedVolume(0);
    GpuBrickedVolume uploaded = uploadAll(bricked, {false, 0});
    Image fromFile = test::raycaster().render(uploaded, camera, s);
    Image inMemory = gpu(v, camera, s);
    EXPECT_EQ(test::compareImages(fromFile, inMemory).differing, 0u);
}

}  // namespace
}  // namespace brickray
