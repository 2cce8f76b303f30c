// brickray bench tf-edit: time from a transfer-function edit to updated skip maps, against the
// brick count. Each volume is bricked (B = 32) with region min/max at --region, and each method
// gets skip maps of its own, built for --tf. Every round edits to --tf-edit and back; an edit's
// time is the host building the skip request from the new function (table sampled and corrected
// for the step, GpuRaycaster::skipRequest) plus the rebuild finished on the GPU, which the
// viewer pays before the next frame. Methods run interleaved, round 0 warms up.
#include <algorithm>
#include <chrono>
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

struct EditRun {
    SkipMethod method;
    std::unique_ptr<GpuSkipMaps> maps;
    std::vector<double> ms;
};

struct Volume {
    const LoadedVolume& loaded;
    const GpuBrickedVolume& gpu;
    const Camera& camera;
    GpuRaycaster& raycaster;
};

/// One edit: the skip request of `settings` built on the host, then the maps rebuilt for it.
double timeEdit(const Volume& v, GpuSkipMaps& maps, const RenderSettings& settings) {
    auto start = std::chrono::steady_clock::now();
    SkipMapRequest request = GpuRaycaster::skipRequest(v.loaded.desc, settings);
    BR_CHECK(!request.table.empty());
    double requestMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    // The frame builds the same request again (untimed) and rebuilds the maps from it.
    return requestMs + rebuildThroughFrame(v.raycaster, v.gpu, maps, v.camera, settings);
}

/// Bricks the min/max occupancy of `settings` marks occupied (after rebuilding `maps` for it).
size_t occupiedBricks(const Volume& v, GpuSkipMaps& maps, RenderSettings settings) {
    settings.method = SkipMethod::Bricks;  // the only method that builds the brick map
    rebuildThroughFrame(v.raycaster, v.gpu, maps, v.camera, settings);
    std::vector<uint8_t> bricks = GpuSkipMaps::download(maps.brickOccupancy());
    return size_t(std::count(bricks.begin(), bricks.end(), uint8_t(1)));
}

/// The CSV rows of one volume, one per method.
std::string measureVolume(const TfEditOptions& o, const std::string& spec,
                          const std::vector<SkipMethod>& methods, RenderSettings before,
                          RenderSettings after) {
    LoadedVolume loaded = loadVolume(spec, kBenchBrickSize, o.region);
    checkRegionSize(o.region, loaded.bricked.layout.brickSize, "--region");
    GpuBrickedVolume gpu = uploadAll(loaded.bricked, {true, 0});
    Camera camera = parseCamera("", "", loaded.desc);
    GpuRaycaster raycaster;
    Volume v{loaded, gpu, camera, raycaster};
    const BrickLayout& layout = loaded.bricked.layout;
    std::vector<EditRun> runs;
    for (SkipMethod m : methods)
        runs.push_back({m,
                        std::make_unique<GpuSkipMaps>(ShaderLibrary(), loaded.regions,
                                                      layout.gridDims(), layout.brickSize),
                        {}});
    size_t occupiedAfter = occupiedBricks(v, *runs[0].maps, after);
    size_t occupiedBefore = occupiedBricks(v, *runs[0].maps, before);
    for (EditRun& run : runs) {
        before.method = after.method = run.method;
        rebuildThroughFrame(raycaster, gpu, *run.maps, camera, before);
    }
    for (int r = 0; r <= o.rounds; ++r)
        for (EditRun& run : runs) {
            before.method = after.method = run.method;
            double edit = timeEdit(v, *run.maps, after), back = timeEdit(v, *run.maps, before);
            if (r > 0) run.ms.insert(run.ms.end(), {edit, back});  // round 0 compiles, warms up
        }
    glm::ivec3 d = loaded.desc.dims, rd = loaded.regions.dims;
    std::string rows;
    for (const EditRun& run : runs) {
        Timing t = summarize(run.ms);
        char line[512];
        std::snprintf(line, sizeof line, "%s,%dx%dx%d,%zu,%zu,%s,%.3f,%.3f,%.3f,%zu,%zu\n",
                      spec.c_str(), d.x, d.y, d.z, layout.brickCount(),
                      size_t(rd.x) * size_t(rd.y) * size_t(rd.z),
                      std::string(skipMethodName(run.method)).c_str(), t.medianMs, t.minMs, t.maxMs,
                      occupiedBefore, occupiedAfter);
        rows += line;
    }
    return rows;
}

}  // namespace

int benchTfEdit(const TfEditOptions& o) {
    checkRunOptions(o.rounds, o.csv);
    std::vector<SkipMethod> methods = parseMethods(o.methods);
    if (o.volumes.empty()) throw InputError("--volumes: no volume given");
    checkRegionSize(o.region, kBenchBrickSize, "--region");
    RenderSettings before, after;
    before.stepVoxels = after.stepVoxels = o.step;
    before.regionSize = after.regionSize = o.region;
    before.transferFunction = TransferFunction::parse(o.tf);
    after.transferFunction = TransferFunction::parse(o.tfEdit);
    validate(before);

    auto context = gl::Context::createHeadless(false);
    char header[1024];
    std::snprintf(header, sizeof header,
                  "# %s, tf %s edited to %s and back, region %d, B %d, step %g, %d rounds of two "
                  "edits after a warm-up\n",
                  context->renderer().c_str(), o.tf.c_str(), o.tfEdit.c_str(), o.region,
                  kBenchBrickSize, o.step, o.rounds);
    std::string csv = std::string(header) +
                      "dataset,dims,bricks,regions,method,median_ms,min_ms,max_ms,"
                      "bricks_occupied_tf,bricks_occupied_edit\n";
    for (const std::string& spec : o.volumes) {
        csv += measureVolume(o, spec, methods, before, after);
        std::printf("%s done\n", spec.c_str());
        std::fflush(stdout);
    }
    csv.pop_back();  // writeTextFile ends the file with its own newline
    writeTextFile(o.csv, csv);
    std::printf("%zu rows -> %s\n", o.volumes.size() * methods.size(), o.csv.c_str());
    return 0;
}

}  // namespace brickray::tools
