// brickray bench residency: one view of a .brk file streamed under each GPU budget, each from a
// cold start (a new manager, nothing resident but the pinned coarse levels), chebyshev skipping,
// waiting for the reads between frames (renderStreaming), until a frame is final or the view has
// converged. The seconds include opening the manager; the bytes are exact. A budget too small to
// open is reported on stderr and left out of the CSV.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include <brickray/bricking/brk_file.h>
#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/raycast/streaming_render.h>

#include "bench.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

struct Bench {
    const BrkFile& file;
    const RenderSettings& settings;
    const Camera& camera;
    GpuRaycaster& raycaster;
};

/// The CSV row of one budget, or "" when the budget cannot open the file.
std::string measureBudget(Bench& b, double mib) {
    ResidencyOptions o;
    o.gpuBudget = uint64_t(mib * double(1 << 20));
    o.uploadBudget = 256ull << 20;
    auto start = std::chrono::steady_clock::now();
    StreamingVolume v;
    try {
        v = openStreaming(b.file, std::make_shared<BrkFileReader>(b.file), b.settings, o);
    } catch (const InputError& e) {
        std::fprintf(stderr, "budget %g MiB: %s\n", mib, e.what());
        return "";
    }
    RenderSettings sv = b.settings;
    sv.regionSize = v.regionSize;
    StreamedFrame f = renderStreaming(*v.residency, b.raycaster, v.maps.get(), b.camera, sv, 400);
    double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The working set at the level the converged frame drew (the shifted one when it did not fit).
    WorkingSet ws = measureWorkingSet(b.file, b.raycaster, v.maps.get(), b.camera, sv, 1.0,
                                      f.report.levelShift);
    const ResidencyTotals& t = v.residency->totals();
    char line[512];
    std::snprintf(line, sizeof line, "%g,%d,%d,%d,%.3f,%d,%d,%llu,%llu,%.3f,%llu,%.4f,%llu,%llu\n",
                  mib, v.regionSize, v.residency->capacity(), f.frames, seconds, f.final ? 1 : 0,
                  f.report.levelShift, static_cast<unsigned long long>(t.bytesRead),
                  static_cast<unsigned long long>(ws.total.storedBytes),
                  ws.total.storedBytes ? double(t.bytesRead) / double(ws.total.storedBytes) : 0.0,
                  static_cast<unsigned long long>(t.gpuPeakBytes),
                  double(t.gpuPeakBytes) / double(o.gpuBudget),
                  static_cast<unsigned long long>(t.bricksLoaded),
                  static_cast<unsigned long long>(ws.total.bricks));
    return line;
}

}  // namespace

int benchResidency(const ResidencyBenchOptions& o) {
    checkCsvFolder(o.csv);
    if (o.size < 1) throw InputError("--size must be at least 1");
    if (o.budgetsMiB.empty()) throw InputError("--budgets: no budget given");
    for (double mib : o.budgetsMiB)
        if (!(mib > 0) || mib > 1e9) throw InputError("--budgets: a budget must be MiB > 0");
    BrkFile file(o.file);
    RenderSettings s;
    s.width = s.height = o.size;
    s.method = SkipMethod::Chebyshev;
    s.transferFunction = TransferFunction::parse(o.tf);
    Camera camera = Camera::parseOrbit(o.orbit, file.desc(0));
    auto context = gl::Context::createHeadless(false);
    GpuRaycaster raycaster;
    Bench bench{file, s, camera, raycaster};

    const VolumeDesc& d = file.desc(0);
    uint64_t dense = uint64_t(d.voxelCount()) * voxelTypeSize(d.type);
    char header[1024];
    std::snprintf(header, sizeof header,
                  "# %s, %s (%dx%dx%d), %.2f GiB dense, %d levels; view %s, %dx%d, tf %s\n",
                  context->renderer().c_str(), o.file.c_str(), d.dims.x, d.dims.y, d.dims.z,
                  double(dense) / double(1ull << 30), file.levelCount(), o.orbit.c_str(), o.size,
                  o.size, o.tf.c_str());
    std::string csv = std::string(header) +
                      "budget_mib,region,pool_slots,frames,seconds,final,level_shift,bytes_read,"
                      "working_set_bytes,read_ratio,gpu_peak_bytes,peak_over_budget,bricks_loaded,"
                      "working_set_bricks\n";
    size_t rows = 0;
    for (double mib : o.budgetsMiB) {
        std::string row = measureBudget(bench, mib);
        if (row.empty()) continue;
        csv += row;
        ++rows;
        std::printf("%s", row.c_str());  // a budget takes minutes on a large file: show each
        std::fflush(stdout);
    }
    csv.pop_back();  // writeTextFile ends the file with its own newline
    writeTextFile(o.csv, csv);
    std::printf("%zu rows -> %s\n", rows, o.csv.c_str());
    return 0;
}

}  // namespace brickray::tools
