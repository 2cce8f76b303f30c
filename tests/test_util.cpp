#include "test_util.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string_view>

#include <gtest/gtest.h>

#include <br_shared.h>
#include <brickray/core/shader.h>

namespace brickray::test {
namespace {
std::unique_ptr<gl::Context>& slot() {
    static std::unique_ptr<gl::Context> ctx;
    return ctx;
}
}  // namespace

gl::Context& context() {
    if (!slot()) slot() = gl::Context::createHeadless(true);
    return *slot();
}

bool hasContext() {
    return slot() != nullptr;
}

std::string outputDir() {
    const char* env = std::getenv("BRICKRAY_TEST_OUT");
    std::filesystem::path dir =
        env && *env ? env : std::filesystem::temp_directory_path() / "brickray-test";
    std::filesystem::create_directories(dir);
    return dir.string();
}

bool quick() {
    const char* env = std::getenv("BRICKRAY_TEST_QUICK");
    return env && *env && std::string_view(env) != "0";
}

ImageDiff compareImages(const Image& a, const Image& b, double threshold) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    ImageDiff d;
    if (a.pixels.size() != b.pixels.size() || a.pixels.empty()) return d;
    double sumSq = 0.0, sum = 0.0;
    size_t over = 0, n = a.pixels.size() * 4;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 4; ++c) {
            float fa = a.pixels[i][c], fb = b.pixels[i][c];
            if (fa != fb) ++d.differing;
            double e = std::abs(double(fa) - double(fb)) * 255.0;
            d.maxAbs = std::max(d.maxAbs, e);
            sum += e;
            sumSq += e * e;
            if (e > threshold) ++over;
        }
    d.meanAbs = sum / double(n);
    double mse = sumSq / double(n);
    d.psnr = mse == 0.0 ? std::numeric_limits<double>::infinity()
                        : 10.0 * std::log10(255.0 * 255.0 / mse);
    d.fractionOver = double(over) / double(n);
    return d;
}

glm::dmat3 rotationAbout(int axis, double degrees) {
    const double radians = degrees * 3.14159265358979323846 / 180.0;
    const double c = std::cos(radians), s = std::sin(radians);
    glm::dmat3 r(1.0);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    r[a][a] = c, r[a][b] = s, r[b][a] = -s, r[b][b] = c;
    return r;
}

double coverage(const Image& image, float alpha) {
    size_t covered = 0;
    for (const glm::vec4& p : image.pixels) covered += p.a > alpha;
    return image.pixels.empty() ? 0.0 : double(covered) / double(image.pixels.size());
}

void writeComparison(const std::string& name, const Image& a, const Image& b) {
    std::filesystem::path dir = std::filesystem::path(outputDir()) / name;
    std::filesystem::create_directories(dir);
    writeImage(a, (dir / "a.png").string());
    writeImage(b, (dir / "b.png").string());
    Image diff(a.width, a.height);
    for (size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i) {
        glm::vec4 e = glm::abs(a.pixels[i] - b.pixels[i]) * 16.0f;
        diff.pixels[i] = glm::vec4(glm::vec3(e), 1.0f);
    }
    writeImage(diff, (dir / "diff.png").string());
}

void runProbes(const std::string& shader, void* probes, size_t count, size_t probeBytes,
               const std::map<std::string, std::string>& defines) {
    gl::Buffer buffer(16 + count * probeBytes);
    uint32_t n = uint32_t(count);
    buffer.upload(0, 4, &n);
    buffer.upload(16, count * probeBytes, probes);
    buffer.bindStorage(shared::BR_BIND_DEBUG);
    ShaderLibrary().compute(shader, defines).dispatch({(n + 63) / 64, 1, 1});
    buffer.download(16, count * probeBytes, probes);
}

}  // namespace brickray::test
