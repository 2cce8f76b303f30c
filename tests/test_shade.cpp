// Shaded DVR (RenderSettings::shade): every visible sample lit by the headlight with the normal
// from its gradient, opacity unchanged. Checked against an analytic answer (a linear ramp has
// one gradient everywhere, so a shaded pixel is the unshaded one times the lighting of that one
// normal plus its specular term), against the CPU reference, and for lossless skipping with the
// 1D and the 2D transfer function.
#include <cmath>

#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>
#include <brickray/raycast/transfer_function_2d.h>

#include <br_shared.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::Scene;

RenderSettings shadeSettings(int size, const std::string& tf, bool shade) {
    RenderSettings s;
    s.width = s.height = size;
    s.stepVoxels = 0.5;
    s.transferFunction = TransferFunction::parse(tf);
    s.interpolation = Interpolation::LinearExact;
    s.regionSize = 8;
    s.shade = shade;
    return s;
}

// value = x on a ramp: the gradient is +x everywhere away from the x faces (the transfer
// function shows values 12 to 27 only, far from them), so every visible sample of a ray has the
// same normal n (+x or -x, whichever faces the eye) and the same lighting. Compositing is linear
// in colour with opacities unchanged, so shaded = unshaded * (ambient + diffuse * n.l) +
// specular * (n.h)^exponent * alpha, pixel by pixel, computed here from the camera alone.
TEST_F(GlTest, ShadedRampIsTheUnshadedOneLitByItsOneNormal) {
    Scene scene(generate("ramp", {40, 36, 32}), 16, 8);
    for (double az : {30.0, 150.0, 260.0}) {
        SCOPED_TRACE("azimuth " + std::to_string(az));
        Camera camera = Camera::orbit(scene.volume.desc(), az, 25, 2.2);
        RenderSettings s =
            shadeSettings(64, "points:0,0;0.3,0;0.31,0.2;0.69,0.2;0.7,0;1,0@0,39", false);
        Image plain = scene.render(camera, s);
        s.shade = true;
        Image shaded = scene.render(camera, s);
        CameraBasis b = cameraBasis(camera);
        glm::dvec3 light = shared::br_headlight(b.forward, b.up, b.right);
        size_t checked = 0;
        double worst = 0.0;
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
                glm::dvec4 u = plain.at(x, y), v = shaded.at(x, y);
                ASSERT_EQ(u.a, v.a) << "opacity changed at " << x << "," << y;
                if (u.a < 0.05) continue;
                glm::dvec3 dir = camera.rayDirection(x, y, s.width, s.height);
                glm::dvec3 n(dir.x > 0.0 ? -1.0 : 1.0, 0.0, 0.0);  // +x, turned to the eye
                double diffuse = std::max(glm::dot(n, light), 0.0);
                double specular = std::pow(std::max(glm::dot(n, glm::normalize(light - dir)), 0.0),
                                           shared::BR_SHADE_EXPONENT);
                glm::dvec3 expected = glm::dvec3(u) * (shared::BR_SHADE_AMBIENT +
                                                       shared::BR_SHADE_DIFFUSE * diffuse) +
                                      shared::BR_SHADE_SPECULAR * specular * u.a;
                for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(v[c] - expected[c]));
                ++checked;
            }
        EXPECT_GT(checked, 500u);
        EXPECT_LT(worst, 2e-4);
        EXPECT_GT(test::compareImages(plain, shaded).differing, 1000u);
    }
}

// The GPU and the CPU reference light alike: with trilinear in the shader, within float
// rounding (the gradient's differences amplify it), on a volume with gradients in every
// direction; the iso mode, lit by the same function, too.
TEST_F(GlTest, ShadedGpuFrameMatchesTheShadedReference) {
    Scene scene(generate("rock", {48, 44, 40}), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    RenderSettings s = shadeSettings(64, "bone", true);
    Image gpu = scene.render(camera, s);
    Image ref = renderReference(scene.volume, camera, s);
    s.shade = false;
    Image plainRef = renderReference(scene.volume, camera, s);
    test::ImageDiff d = test::compareImages(gpu, ref);
    if (d.psnr < 70.0) test::writeComparison("shade-gpu-vs-ref", gpu, ref);
    EXPECT_GE(d.psnr, 70.0);
    EXPECT_EQ(d.fractionOver, 0.0);
    EXPECT_LT(test::compareImages(gpu, plainRef).psnr, 40.0);  // shading is not a no-op
    EXPECT_GE(test::coverage(gpu), 0.2);
}

// Skipped samples are transparent and are never lit, and the gradient of a visible sample does
// not depend on how the ray got there: every lossless method equals none when shaded, with the
// 1D table and with the 2D table (which computes the gradient once for both).
TEST_F(GlTest, EveryLosslessMethodEqualsNoneWhenShaded) {
    Scene scene(generate("vessels", {45, 38, 33}), 16, 8);
    TransferFunction2D tf2d;
    tf2d.widgets.push_back({{0.3, 1.0}, {5.0, 1e9}, {1.0, 0.6, 0.4}, 0.4});
    for (bool use2D : {false, true})
        for (double az : {30.0, 200.0}) {
            SCOPED_TRACE(std::string(use2D ? "2D" : "1D") + " az " + std::to_string(az));
            Camera camera = Camera::orbit(scene.volume.desc(), az, 20, az > 100 ? 0.3 : 2.2);
            RenderSettings s = shadeSettings(48, "vessels", true);
            s.interpolation = Interpolation::Linear;
            if (use2D) s.transferFunction2D = tf2d;
            Image none = scene.render(camera, s);
            EXPECT_GE(test::coverage(none), 0.02);
            for (SkipMethod m : {SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                                 SkipMethod::ChebyshevAniso}) {
                s.method = m;
                EXPECT_EQ(test::compareImages(scene.render(camera, s), none).differing, 0u)
                    << skipMethodName(m);
            }
        }
}

}  // namespace
}  // namespace brickray
