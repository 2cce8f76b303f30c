// First-light benchmark: frame time of the GPU ray caster by sampling method (hardware
// trilinear, shader trilinear, nearest) and bricked against one dense texture, each against the
// CPU reference renderer for accuracy (PSNR), measured interleaved in one run so that machine
// noise hits every method alike. Usage: bench_first_light [SIZE] [IMAGE] [ROUNDS]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/generators.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>

using namespace brickray;

namespace {

double psnr(const Image& a, const Image& b) {
    double sq = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 4; ++c) {
            double e = (double(a.pixels[i][c]) - double(b.pixels[i][c])) * 255.0;
            sq += e * e;
        }
    double mse = sq / double(a.pixels.size() * 4);
    return mse == 0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / mse);
}

struct Method {
    const char* name;
    Interpolation interp;
    bool dense;
    std::vector<double> ms;
    Image image;
    RenderStats stats;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    int size = argc > 1 ? std::atoi(argv[1]) : 256;
    int imageSize = argc > 2 ? std::atoi(argv[2]) : 512;
    int rounds = argc > 3 ? std::atoi(argv[3]) : 5;
    auto context = gl::Context::createHeadless(false);
    std::printf(
        "# renderer: %s\n# volume size %d^3, image %dx%d, step 0.5 voxel, %d interleaved rounds\n",
        context->renderer().c_str(), size, imageSize, imageSize, rounds);
    std::printf(
        "| volume | method | median ms | ratio to bricked linear | samples/ray | PSNR vs CPU "
        "reference (dB) |\n");
    std::printf("|---|---|---|---|---|---|\n");
    GpuRaycaster raycaster;
    for (const char* name : {"vessels", "rock"}) {
        DenseVolume volume = generateDense(*makeGenerator(name, glm::ivec3(size)));
        RenderSettings s;
        s.width = s.height = imageSize;
        s.transferFunction =
            TransferFunction::parse(std::string(name) == "rock" ? "bone" : "vessels");
        Camera camera = Camera::orbit(volume.desc(), 30, 20, 2.5);
        BrickedVolume bricked = brickVolume(volume, 32, 1);
        GpuBrickedVolume gpuLinear = uploadAll(bricked, {true, 0});
        GpuBrickedVolume gpuTexel = uploadAll(bricked, {false, 0});
        GpuDenseVolume denseLinear = uploadDense(volume, true);
        std::vector<Method> methods = {
            {"bricked, hardware trilinear", Interpolation::Linear, false, {}, {}, {}},
            {"bricked, shader trilinear", Interpolation::LinearExact, false, {}, {}, {}},
            {"bricked, nearest", Interpolation::Nearest, false, {}, {}, {}},
            {"dense texture, hardware trilinear", Interpolation::Linear, true, {}, {}, {}}};
        for (int r = 0; r < rounds + 1; ++r)
            for (Method& m : methods) {
                s.interpolation = m.interp;
                m.image = m.dense ? raycaster.render(denseLinear, camera, s, &m.stats)
                          : usesHardwareFilter(m.interp)
                              ? raycaster.render(gpuLinear, camera, s, &m.stats)
                              : raycaster.render(gpuTexel, camera, s, &m.stats);
                if (r > 0) m.ms.push_back(m.stats.frameMs);  // round 0 warms up
            }
        s.interpolation = Interpolation::Linear;
        RenderStats refStats;
        Image reference = renderReference(volume, camera, s, {}, &refStats);
        double base = median(methods[0].ms);
        for (Method& m : methods)
            std::printf("| %s | %s | %.1f | %.2f | %.1f | %.1f |\n", name, m.name, median(m.ms),
                        median(m.ms) / base, double(m.stats.samples) / double(m.stats.rays),
                        psnr(m.image, reference));
        std::printf("| %s | CPU reference (double, 2 threads) | %.1f | %.2f | %.1f | - |\n", name,
                    refStats.frameMs, refStats.frameMs / base,
                    double(refStats.samples) / double(refStats.rays));
    }
    return 0;
}
