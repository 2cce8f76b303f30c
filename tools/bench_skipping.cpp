// brickray bench skipping: every empty-space skipping method against method none on one volume
// (B = 32, R = 8, step 0.5, hardware trilinear, orbit 30,20,2.2): frame time, samples and map
// reads per ray, interleaved in one run (round 0 compiles and warms up); the share of samples in
// empty regions, counted in a separate untimed pass (the count costs a fetch per sample); and the
// skip-map rebuild after a transfer-function edit of min/max occupancy against the
// voxel-classified one, which reads every voxel.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/raycast/gpu_raycaster.h>

#include "bench.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

constexpr int kRegionSize = 8;

const SkipMethod kMethods[] = {SkipMethod::None,           SkipMethod::Bricks,
                               SkipMethod::Occupancy,      SkipMethod::Chebyshev,
                               SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified};

struct Row {
    SkipMethod method;
    std::vector<double> ms, rebuildMs;
    RenderStats stats;
    double emptyFraction = 0;
};

struct Bench {
    const GpuBrickedVolume& gpu;
    GpuSkipMaps& maps;
    const Camera& camera;
    GpuRaycaster& raycaster;
};

void measureFrames(Bench& b, RenderSettings s, std::vector<Row>& rows, int rounds) {
    // Counting samples in empty regions costs a fetch per sample: a separate, untimed pass.
    s.countEmptySamples = true;
    for (Row& row : rows) {
        s.method = row.method;
        RenderStats st;
        b.raycaster.render(b.gpu, &b.maps, b.camera, s, &st);
        row.emptyFraction = st.samples ? double(st.samplesEmpty) / double(st.samples) : 0.0;
    }
    s.countEmptySamples = false;
    for (int r = 0; r < rounds + 1; ++r)
        for (Row& row : rows) {
            s.method = row.method;
            RenderStats st;
            b.raycaster.render(b.gpu, &b.maps, b.camera, s, &st);
            row.stats = st;
            if (r > 0) row.ms.push_back(st.frameMs);  // round 0 compiles and warms up
        }
}

/// Rebuilds after a transfer-function edit: min/max occupancy with the isotropic map, with the 8
/// octant maps, and voxel-classified occupancy. The methods alternate on one set of maps, so that
/// every frame rebuilds (rebuildThroughFrame).
void measureRebuilds(Bench& b, const RenderSettings& s, std::vector<Row>& rows, int rounds) {
    const SkipMethod rebuilt[] = {SkipMethod::Chebyshev, SkipMethod::ChebyshevAniso,
                                  SkipMethod::VoxelClassified};
    for (int r = 0; r < rounds + 1; ++r)
        for (SkipMethod method : rebuilt) {
            RenderSettings t = s;
            t.method = method;
            double ms = rebuildThroughFrame(b.raycaster, b.gpu, b.maps, b.camera, t);
            auto row = std::find_if(rows.begin(), rows.end(),
                                    [&](const Row& x) { return x.method == method; });
            if (r > 0) row->rebuildMs.push_back(ms);
        }
}

std::string csvRows(const std::vector<Row>& rows) {
    double noneMs = summarize(rows[0].ms).medianMs, noneSamples = double(rows[0].stats.samples);
    double voxelRebuildMs = summarize(rows.back().rebuildMs).medianMs;
    std::string csv;
    for (const Row& row : rows) {
        const RenderStats& st = row.stats;
        double ms = summarize(row.ms).medianMs;
        // The rebuild columns stay empty for the methods whose rebuild is not measured.
        char rebuild[64] = "";
        if (!row.rebuildMs.empty()) {
            double rebuildMs = summarize(row.rebuildMs).medianMs;
            std::snprintf(rebuild, sizeof rebuild, "%.2f,%.1f", rebuildMs,
                          voxelRebuildMs / rebuildMs);
        } else {
            std::snprintf(rebuild, sizeof rebuild, ",");
        }
        char line[512];
        std::snprintf(line, sizeof line, "%s,%.1f,%.2f,%.1f,%.1f,%.2f,%.1f,%s\n",
                      std::string(skipMethodName(row.method)).c_str(), ms, noneMs / ms,
                      double(st.samples) / double(st.rays),
                      noneSamples / std::max(1.0, double(st.samples)), 100.0 * row.emptyFraction,
                      double(st.mapReads) / double(st.rays), rebuild);
        csv += line;
    }
    return csv;
}

}  // namespace

int benchSkipping(const SkippingOptions& o) {
    checkRunOptions(o.rounds, o.csv);
    if (o.size < 1) throw InputError("--size must be at least 1");
    RenderSettings s;
    s.width = s.height = o.size;
    s.transferFunction = TransferFunction::parse(o.tf);
    s.regionSize = kRegionSize;
    validate(s);
    LoadedVolume volume = loadVolume(o.volume, kBenchBrickSize, kRegionSize);
    checkRegionSize(kRegionSize, volume.bricked.layout.brickSize, o.volume + ": region");
    auto context = gl::Context::createHeadless(false);
    GpuBrickedVolume gpu = uploadAll(volume.bricked, {true, 0});
    GpuSkipMaps maps(ShaderLibrary(), volume.regions, volume.bricked.layout.gridDims(),
                     volume.bricked.layout.brickSize);
    GpuRaycaster raycaster;
    Camera camera = Camera::orbit(volume.desc, 30, 20, 2.2);
    Bench bench{gpu, maps, camera, raycaster};
    std::vector<Row> rows;
    for (SkipMethod m : kMethods) rows.push_back({m, {}, {}, {}, 0});
    measureFrames(bench, s, rows, o.rounds);
    std::vector<uint8_t> occupancy = GpuSkipMaps::download(maps.occupancy());
    double occupied =
        double(std::count(occupancy.begin(), occupancy.end(), 1)) / double(occupancy.size());
    std::printf("%s: frames timed\n", o.volume.c_str());
    std::fflush(stdout);
    measureRebuilds(bench, s, rows, o.rounds);

    glm::ivec3 d = volume.desc.dims;
    char header[1024];
    std::snprintf(header, sizeof header,
                  "# %s, %s (%dx%dx%d), tf %s, %dx%d, step 0.5, B %d, R %d, %d rounds after a "
                  "warm-up, %.2f%% of regions occupied (min/max, this tf), skip maps %.2f MiB "
                  "(with octant maps); rebuild_vs_voxel_classified: how many times faster\n",
                  context->renderer().c_str(), o.volume.c_str(), d.x, d.y, d.z, o.tf.c_str(),
                  o.size, o.size, volume.bricked.layout.brickSize, kRegionSize, o.rounds,
                  100.0 * occupied, double(maps.bytes()) / (1024.0 * 1024.0));
    std::string csv = std::string(header) +
                      "method,median_ms,speedup_vs_none,samples_per_ray,fewer_samples_vs_none,"
                      "empty_sample_percent,map_reads_per_ray,rebuild_ms,"
                      "rebuild_vs_voxel_classified\n" +
                      csvRows(rows);
    csv.pop_back();  // writeTextFile ends the file with its own newline
    writeTextFile(o.csv, csv);
    std::printf("%s: %zu rows -> %s\n", o.volume.c_str(), rows.size(), o.csv.c_str());
    return 0;
}

}  // namespace brickray::tools
