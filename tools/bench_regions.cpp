// brickray bench regions: the region size sweep. The volume is bricked once (B = 32); for each
// region size R, region min/max are computed at R and every method gets skip maps of its own,
// so that a method's memory (GpuSkipMaps::bytes) is what it allocates and its frames never
// rebuild. Frames are timed in interleaved rounds. Rebuilds are timed in rounds of their own:
// each measured rebuild follows a rebuild for another method on the same maps, so that
// ensure() never reuses them, and both run through a frame (rebuildThroughFrame).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/raycast/gpu_raycaster.h>

#include "bench.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

struct MethodRun {
    SkipMethod method;
    std::unique_ptr<GpuSkipMaps> maps;
    std::vector<double> frameMs, rebuildMs;
    RenderStats stats;  ///< of the last frame (the counts do not change between rounds)
};

/// A method whose request differs from `m`'s, so that alternating the two rebuilds every time.
SkipMethod otherMethod(SkipMethod m) {
    return m == SkipMethod::None ? SkipMethod::Bricks : SkipMethod::None;
}

struct Bench {
    const RegionsOptions& options;
    const LoadedVolume& volume;
    const GpuBrickedVolume& gpu;
    const Camera& camera;
    GpuRaycaster& raycaster;
    RenderSettings settings;
};

void timeFrames(Bench& b, std::vector<MethodRun>& runs) {
    for (int r = 0; r <= b.options.rounds; ++r)
        for (MethodRun& run : runs) {
            b.settings.method = run.method;
            RenderStats stats;
            b.raycaster.render(b.gpu, run.maps.get(), b.camera, b.settings, &stats);
            run.stats = stats;
            if (r > 0) run.frameMs.push_back(stats.frameMs);  // round 0 compiles and warms up
        }
}

void timeRebuilds(Bench& b, std::vector<MethodRun>& runs) {
    RenderSettings s = b.settings;
    for (int r = 0; r <= b.options.rounds; ++r)
        for (MethodRun& run : runs) {
            s.method = otherMethod(run.method);
            rebuildThroughFrame(b.raycaster, b.gpu, *run.maps, b.camera, s);
            s.method = run.method;
            double ms = rebuildThroughFrame(b.raycaster, b.gpu, *run.maps, b.camera, s);
            if (r > 0) run.rebuildMs.push_back(ms);
        }
}

/// The CSV rows of one region size, one per method.
std::string measureRegionSize(Bench& b, int region, const std::vector<SkipMethod>& methods) {
    const BrickLayout& layout = b.volume.bricked.layout;
    RegionGrid regions = computeRegionMinMax(b.volume.bricked, region);
    b.settings.regionSize = region;  // the ray caster requires the maps' region size
    std::vector<MethodRun> runs;
    for (SkipMethod m : methods)
        runs.push_back({m,
                        std::make_unique<GpuSkipMaps>(ShaderLibrary(), regions, layout.gridDims(),
                                                      layout.brickSize),
                        {},
                        {},
                        {}});
    timeFrames(b, runs);
    timeRebuilds(b, runs);
    std::string rows;
    for (const MethodRun& run : runs) {
        Timing frame = summarize(run.frameMs);
        double rays = double(run.stats.rays);
        char line[512];
        std::snprintf(line, sizeof line, "%s,%d,%s,%.2f,%.2f,%.2f,%.2f,%.2f,%zu,%.3f\n",
                      b.options.name.c_str(), region,
                      std::string(skipMethodName(run.method)).c_str(), frame.medianMs, frame.minMs,
                      frame.maxMs, double(run.stats.samples) / rays,
                      double(run.stats.mapReads) / rays, run.maps->bytes(),
                      summarize(run.rebuildMs).medianMs);
        rows += line;
    }
    return rows;
}

}  // namespace

int benchRegions(const RegionsOptions& options) {
    RegionsOptions o = options;
    if (o.name.empty()) o.name = o.volume;
    checkRunOptions(o.rounds, o.csv);
    std::vector<SkipMethod> methods = parseMethods(o.methods);
    if (o.regions.empty()) throw InputError("--regions: no region size given");
    for (int r : o.regions) checkRegionSize(r, kBenchBrickSize, "--regions");
    RenderSettings settings;
    settings.width = settings.height = o.size;
    settings.stepVoxels = o.step;
    settings.transferFunction = TransferFunction::parse(o.tf);
    settings.regionSize = o.regions.front();
    validate(settings);

    LoadedVolume volume = loadVolume(o.volume, kBenchBrickSize, o.regions.front(), false);
    for (int r : o.regions) checkRegionSize(r, volume.bricked.layout.brickSize, "--regions");
    Camera camera = parseCamera("", o.orbit, volume.desc);
    auto context = gl::Context::createHeadless(false);
    GpuBrickedVolume gpu = uploadAll(volume.bricked, {true, 0});
    GpuRaycaster raycaster;
    Bench bench{o, volume, gpu, camera, raycaster, settings};

    glm::ivec3 d = volume.desc.dims;
    char header[1024];
    std::snprintf(header, sizeof header,
                  "# %s, %s (%dx%dx%d), tf %s, %dx%d, step %g, orbit %s, B %d, %d rounds after a "
                  "warm-up\n",
                  context->renderer().c_str(), o.volume.c_str(), d.x, d.y, d.z, o.tf.c_str(),
                  o.size, o.size, o.step, o.orbit.c_str(), volume.bricked.layout.brickSize,
                  o.rounds);
    std::string csv = std::string(header) +
                      "dataset,region,method,median_ms,min_ms,max_ms,samples_per_ray,"
                      "map_reads_per_ray,skipmap_bytes,rebuild_ms\n";
    for (int region : o.regions) {
        csv += measureRegionSize(bench, region, methods);
        std::printf("%s: region %d done\n", o.name.c_str(), region);
        std::fflush(stdout);
    }
    csv.pop_back();  // writeTextFile ends the file with its own newline
    writeTextFile(o.csv, csv);
    std::printf("%s: %zu rows -> %s\n", o.name.c_str(), o.regions.size() * methods.size(),
                o.csv.c_str());
    return 0;
}

}  // namespace brickray::tools
