// Where a frame's time goes (RenderSettings::profile, render --profile): the shader's clock
// ticks per phase are filled, every phase of a DVR and an iso frame gets some, and profiling
// changes nothing in the image.
#include <brickray/core/gl.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::generate;
using test::GlTest;
using test::Scene;

TEST_F(GlTest, AProfiledFrameCountsEveryPhaseAndDrawsTheSameImage) {
    if (!gl::hasExtension("GL_ARB_shader_clock")) GTEST_SKIP() << "no GL_ARB_shader_clock";
    Scene scene(generate("vessels", {48, 44, 40}), 16, 8);
    Camera camera = Camera::orbit(scene.volume.desc(), 30, 20, 2.2);
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Iso}) {
        RenderSettings s = test::rampSettings(Interpolation::Linear, 48);
        s.mode = mode;
        s.isoValue = 0.5 * (scene.volume.desc().valueMin + scene.volume.desc().valueMax);
        RenderStats plain, profiled;
        Image expected = scene.render(camera, s, &plain);
        s.profile = true;
        Image image = scene.render(camera, s, &profiled);
        EXPECT_EQ(test::compareImages(image, expected).differing, 0u);
        EXPECT_EQ(profiled.samples, plain.samples);
        for (double t : plain.phaseTicks) EXPECT_EQ(t, 0.0) << "an unprofiled frame counts none";
        // Set-up, skip tests, samples and classification happen on every hit ray; the end of
        // every ray too.
        for (size_t k = 0; k < profiled.phaseTicks.size(); ++k)
            EXPECT_GT(profiled.phaseTicks[k], 0.0) << "phase " << k << " mode " << int(mode);
        EXPECT_NE(statsJson(profiled).find("\"profile\": {\"setup\": "), std::string::npos);
    }
}

}  // namespace
}  // namespace brickray
