// Residency benchmark: one view of a .brk file streamed under several GPU budgets, each from a
// cold start (a new manager, nothing resident but the pinned coarse levels): frames and seconds to
// the first final frame (or to convergence when the view does not fit), bytes read against the
// view's working set, and peak accounted GPU bytes against the budget. Writes CSV to stdout.
//   bench_residency FILE.brk [IMAGE=512] [BUDGETS_MIB=64,128,256,1024] [TF=ramp:0.6:1]
//   [ORBIT=30,20,1.6]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <brickray/core/error.h>
#include <brickray/raycast/streaming_render.h>

using namespace brickray;

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: bench_residency FILE.brk [IMAGE] [BUDGETS_MIB] [TF] [ORBIT]\n");
        return 2;
    }
    std::string path = argv[1];
    int image = argc > 2 ? std::atoi(argv[2]) : 512;
    std::string budgetList = argc > 3 ? argv[3] : "64,128,256,1024";
    std::string tf = argc > 4 ? argv[4] : "ramp:0.6:1";
    std::string orbit = argc > 5 ? argv[5] : "30,20,1.6";
    auto context = gl::Context::createHeadless(false);
    BrkFile file(path);
    RenderSettings s;
    s.width = s.height = image;
    s.method = SkipMethod::Chebyshev;
    s.transferFunction = TransferFunction::parse(tf);
    Camera camera = Camera::parseOrbit(orbit, file.desc(0));
    GpuRaycaster raycaster;

    uint64_t dense = uint64_t(file.desc(0).voxelCount()) * voxelTypeSize(file.desc(0).type);
    std::fprintf(stderr, "# %s: %dx%dx%d, %.2f GiB dense, %d levels; view %s, %dx%d, tf %s\n",
                 path.c_str(), file.desc(0).dims.x, file.desc(0).dims.y, file.desc(0).dims.z,
                 double(dense) / double(1ull << 30), file.levelCount(), orbit.c_str(), image, image,
                 tf.c_str());
    std::printf(
        "budget_mib,region,pool_slots,frames,seconds,final,level_shift,bytes_read,working_set_"
        "bytes,"
        "read_ratio,gpu_peak_bytes,peak_over_budget,bricks_loaded,working_set_bricks\n");
    std::stringstream list(budgetList);
    std::string item;
    while (std::getline(list, item, ',')) {
        double mib = std::atof(item.c_str());
        ResidencyOptions o;
        o.gpuBudget = uint64_t(mib * double(1 << 20));
        o.uploadBudget = 256ull << 20;
        auto start = std::chrono::steady_clock::now();
        StreamingVolume v;
        try {
            v = openStreaming(file, std::make_shared<BrkFileReader>(file), s, o);
        } catch (const InputError& e) {
            std::fprintf(stderr, "budget %g MiB: %s\n", mib, e.what());
            continue;
        }
        RenderSettings sv = s;
        sv.regionSize = v.regionSize;
        StreamedFrame f = renderStreaming(*v.residency, raycaster, v.maps.get(), camera, sv, 400);
        double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        // The working set at the level the converged frame drew (the shifted one when it did not
        // fit).
        WorkingSet ws =
            measureWorkingSet(file, raycaster, v.maps.get(), camera, sv, 1.0, f.report.levelShift);
        const ResidencyTotals& t = v.residency->totals();
        std::printf("%g,%d,%d,%d,%.3f,%d,%d,%llu,%llu,%.3f,%llu,%.4f,%llu,%llu\n", mib,
                    v.regionSize, v.residency->capacity(), f.frames, seconds, f.final ? 1 : 0,
                    f.report.levelShift, static_cast<unsigned long long>(t.bytesRead),
                    static_cast<unsigned long long>(ws.total.storedBytes),
                    ws.total.storedBytes ? double(t.bytesRead) / double(ws.total.storedBytes) : 0.0,
                    static_cast<unsigned long long>(t.gpuPeakBytes),
                    double(t.gpuPeakBytes) / double(o.gpuBudget),
                    static_cast<unsigned long long>(t.bricksLoaded),
                    static_cast<unsigned long long>(ws.total.bricks));
        std::fflush(stdout);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_residency: %s\n", e.what());
    return 1;
}
