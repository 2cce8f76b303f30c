// brickray bench regions: the region size sweep. The volume is bricked once (B = 32); for each
// region size R, region min/max are computed at R, and every (R, method) configuration gets skip
// maps of its own, so that its memory (GpuSkipMaps::bytes) is what the method allocates at R
// and its frames never rebuild. All configurations, of every R, are timed interleaved (each
// round renders every one once), so that a change of load on the machine does not pass for an
// effect of the region size. Rebuilds are timed in rounds of their own: each measured rebuild
// follows a rebuild for another method on the same maps, so that ensure() never reuses them,
// and both run through a frame (rebuildThroughFrame).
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

struct Config {
    int region;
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
    const GpuBrickedVolume& gpu;
    const Camera& camera;
    GpuRaycaster& raycaster;
    RenderSettings settings;
};

/// Every region size x method, region-major, each with its own maps.
std::vector<Config> makeConfigs(const RegionsOptions& o, const BrickedVolume& bricked,
                                const std::vector<SkipMethod>& methods) {
    const BrickLayout& layout = bricked.layout;
    std::vector<Config> configs;
    for (int region : o.regions) {
        RegionGrid regions = computeRegionMinMax(bricked, region);
        for (SkipMethod m : methods)
            configs.push_back({region,
                               m,
                               std::make_unique<GpuSkipMaps>(ShaderLibrary(), regions,
                                                             layout.gridDims(), layout.brickSize),
                               {},
                               {},
                               {}});
    }
    return configs;
}

void timeFrames(Bench& b, std::vector<Config>& configs) {
    RenderSettings s = b.settings;
    for (int r = 0; r <= b.options.rounds; ++r)
        for (Config& c : configs) {
            s.method = c.method;
            s.regionSize = c.region;  // the ray caster requires the maps' region size
            RenderStats stats;
            b.raycaster.render(b.gpu, c.maps.get(), b.camera, s, &stats);
            c.stats = stats;
            if (r > 0) c.frameMs.push_back(stats.frameMs);  // round 0 compiles and warms up
        }
}

void timeRebuilds(Bench& b, std::vector<Config>& configs) {
    RenderSettings s = b.settings;
    for (int r = 0; r <= b.options.rounds; ++r)
        for (Config& c : configs) {
            s.regionSize = c.region;
            s.method = otherMethod(c.method);
            rebuildThroughFrame(b.raycaster, b.gpu, *c.maps, b.camera, s);
            s.method = c.method;
            double ms = rebuildThroughFrame(b.raycaster, b.gpu, *c.maps, b.camera, s);
            if (r > 0) c.rebuildMs.push_back(ms);
        }
}

std::string csvRow(const std::string& dataset, const Config& c) {
    Timing frame = summarize(c.frameMs);
    double rays = double(c.stats.rays);
    char line[512];
    std::snprintf(line, sizeof line, "%s,%d,%s,%.2f,%.2f,%.2f,%.2f,%.2f,%zu,%.3f\n",
                  dataset.c_str(), c.region, std::string(skipMethodName(c.method)).c_str(),
                  frame.medianMs, frame.minMs, frame.maxMs, double(c.stats.samples) / rays,
                  double(c.stats.mapReads) / rays, c.maps->bytes(),
                  summarize(c.rebuildMs).medianMs);
    return line;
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

    LoadedVolume volume = loadVolume(o.volume, kBenchBrickSize, o.regions.front());
    for (int r : o.regions) checkRegionSize(r, volume.bricked.layout.brickSize, "--regions");
    Camera camera = parseCamera("", o.orbit, volume.desc);
    auto context = gl::Context::createHeadless(false);
    GpuBrickedVolume gpu = uploadAll(volume.bricked, {true, 0});
    GpuRaycaster raycaster;
    Bench bench{o, gpu, camera, raycaster, settings};
    std::vector<Config> configs = makeConfigs(o, volume.bricked, methods);
    timeFrames(bench, configs);
    std::printf("%s: frames timed\n", o.name.c_str());
    std::fflush(stdout);
    timeRebuilds(bench, configs);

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
    for (const Config& c : configs) csv += csvRow(o.name, c);
    csv.pop_back();  // writeTextFile ends the file with its own newline
    writeTextFile(o.csv, csv);
    std::printf("%s: %zu rows -> %s\n", o.name.c_str(), configs.size(), o.csv.c_str());
    return 0;
}

}  // namespace brickray::tools
