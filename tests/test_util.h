// Shared test helpers: one GL context per test process, image comparison with the metrics the
// tolerances are stated in, and an output folder for images a failing test leaves behind.
#pragma once

#include <map>
#include <string>

#include <brickray/core/gl.h>
#include <brickray/core/image.h>

namespace brickray::test {

/// The process's headless GL context (created on first use, with KHR_debug collection on).
/// Every GL error it reports fails the running test (see test_main.cpp).
gl::Context& context();
/// True once context() has been created.
bool hasContext();

/// Folder for images that tests write ($BRICKRAY_TEST_OUT or a temp folder); created on demand.
std::string outputDir();

/// True when the suite runs CI-sized ($BRICKRAY_TEST_QUICK set, and not "0"): the slowest cases
/// then cover fewer levels, views, frames or rounds, each still against its oracle.
/// scripts/test.sh (CI) sets it for both builds; BRICKRAY_TEST_FULL=1 there, or a plain ctest,
/// runs the full cases.
bool quick();

/// Differences of two images in 8-bit units of their premultiplied RGBA channels.
struct ImageDiff {
    double maxAbs = 0.0;      ///< largest channel difference, in 1/255
    double meanAbs = 0.0;     ///< mean channel difference, in 1/255
    double psnr = 0.0;        ///< dB over all channels (infinity when equal)
    double fractionOver = 0;  ///< fraction of channels differing by more than `threshold`/255
    size_t differing = 0;     ///< channels whose float values differ at all
};
ImageDiff compareImages(const Image& a, const Image& b, double threshold = 2.0);

/// The column-vector rotation by `degrees` about axis `axis` (0 x, 1 y, 2 z), right-handed.
glm::dmat3 rotationAbout(int axis, double degrees);

/// Fraction of pixels with alpha above `alpha`.
double coverage(const Image& image, float alpha = 0.02f);

/// Writes a.png, b.png and an amplified |a - b| diff.png under outputDir()/name.
void writeComparison(const std::string& name, const Image& a, const Image& b);

/// Runs the probe shader `shader` (64 invocations a group, one per probe) on `count` probes of
/// `probeBytes` each at BR_BIND_DEBUG: a uint count, padding to 16 bytes, then the probes, which
/// are read back into `probes` in place.
void runProbes(const std::string& shader, void* probes, size_t count, size_t probeBytes,
               const std::map<std::string, std::string>& defines = {});

}  // namespace brickray::test

#include <gtest/gtest.h>

namespace brickray::test {

/// Fixture for tests that use GL: makes the context current and fails the test on any GL error
/// that KHR_debug reported while it ran.
class GlTest : public ::testing::Test {
  protected:
    void SetUp() override { context(); }
    void TearDown() override {
        for (const std::string& message : context().takeDebugErrors())
            ADD_FAILURE() << "GL error reported through KHR_debug: " << message;
    }
};

}  // namespace brickray::test
