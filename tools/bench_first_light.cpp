// brickray bench first-light: the GPU ray caster's frame time by sampling method (hardware
// trilinear, shader trilinear, nearest) on bricks, and on one dense texture, each against the CPU
// reference renderer for accuracy (PSNR), on generated vessels and rock. Step 0.5 voxel, no
// skipping, no early termination, bricks of 32 with a 1-voxel apron. The methods run interleaved
// in one run, so that machine noise hits every method alike; round 0 warms up. The reference
// renders once: its time is one frame, not a median.
#include <cstdio>
#include <string>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/generators.h>
#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>

#include "bench.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

struct Method {
    const char* name;
    Interpolation interp;
    bool dense;
    std::vector<double> ms;
    Image image;
    RenderStats stats;
};

/// The CSV rows of one generated volume: every method, then the CPU reference.
std::string measureVolume(const FirstLightOptions& o, const char* name, GpuRaycaster& raycaster) {
    DenseVolume volume = generateDense(*makeGenerator(name, glm::ivec3(o.volumeSize)));
    RenderSettings s;
    s.width = s.height = o.size;
    s.transferFunction = TransferFunction::parse(std::string(name) == "rock" ? "bone" : "vessels");
    Camera camera = Camera::orbit(volume.desc(), 30, 20, 2.5);
    BrickedVolume bricked = brickVolume(volume, kBenchBrickSize, 1);
    GpuBrickedVolume gpuLinear = uploadAll(bricked, {true, 0});
    GpuBrickedVolume gpuTexel = uploadAll(bricked, {false, 0});
    GpuDenseVolume denseLinear = uploadDense(volume, true);
    std::vector<Method> methods = {
        {"bricked-linear", Interpolation::Linear, false, {}, {}, {}},
        {"bricked-linear-exact", Interpolation::LinearExact, false, {}, {}, {}},
        {"bricked-nearest", Interpolation::Nearest, false, {}, {}, {}},
        {"dense-linear", Interpolation::Linear, true, {}, {}, {}}};
    for (int r = 0; r < o.rounds + 1; ++r)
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
    double base = summarize(methods[0].ms).medianMs;
    std::string rows;
    char line[512];
    for (Method& m : methods) {
        double ms = summarize(m.ms).medianMs;
        std::snprintf(line, sizeof line, "%s,%s,%.1f,%.2f,%.1f,%.1f\n", name, m.name, ms, ms / base,
                      double(m.stats.samples) / double(m.stats.rays),
                      compareImages(m.image, reference).psnrDb);
        rows += line;
    }
    std::snprintf(line, sizeof line, "%s,cpu-reference,%.1f,%.2f,%.1f,\n", name, refStats.frameMs,
                  refStats.frameMs / base, double(refStats.samples) / double(refStats.rays));
    return rows + line;
}

}  // namespace

int benchFirstLight(const FirstLightOptions& o) {
    checkRunOptions(o.rounds, o.csv);
    if (o.volumeSize < 1) throw InputError("--volume-size must be at least 1");
    if (o.size < 1) throw InputError("--size must be at least 1");
    auto context = gl::Context::createHeadless(false);
    char header[1024];
    std::snprintf(header, sizeof header,
                  "# %s, volume size %d^3, image %dx%d, step 0.5 voxel, %d interleaved rounds; "
                  "psnr_db against the CPU reference (double), which renders once\n",
                  context->renderer().c_str(), o.volumeSize, o.size, o.size, o.rounds);
    std::string csv = std::string(header) +
                      "volume,method,median_ms,ratio_to_bricked_linear,samples_per_ray,psnr_db\n";
    GpuRaycaster raycaster;
    for (const char* name : {"vessels", "rock"}) {
        csv += measureVolume(o, name, raycaster);
        std::printf("%s done\n", name);
        std::fflush(stdout);
    }
    csv.pop_back();  // writeTextFile ends the file with its own newline
    writeTextFile(o.csv, csv);
    std::printf("10 rows -> %s\n", o.csv.c_str());
    return 0;
}

}  // namespace brickray::tools
