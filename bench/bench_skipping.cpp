// Empty-space skipping benchmark: frame time and samples per ray of every method against
// method none, interleaved in one run, and the skip-map rebuild time of min/max occupancy
// against the voxel-classified rebuild. Usage:
//   bench_skipping VOLUME TF [IMAGE] [ROUNDS]     VOLUME: gen:NAME:SIZE or a file (NIfTI, NRRD...)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>
#include <brickray/raycast/gpu_raycaster.h>

using namespace brickray;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 3) {
        std::fprintf(stderr, "usage: bench_skipping VOLUME TF [IMAGE] [ROUNDS]\n");
        return 2;
    }
    std::string spec = argv[1], tf = argv[2];
    int imageSize = argc > 3 ? std::atoi(argv[3]) : 512;
    int rounds = argc > 4 ? std::atoi(argv[4]) : 3;
    auto context = gl::Context::createHeadless(false);
    DenseVolume volume = readWholeVolume(spec);
    BrickedVolume bricked = brickVolume(volume, 32, 1);
    GpuBrickedVolume gpu = uploadAll(bricked, {true, 0});
    GpuSkipMaps maps(ShaderLibrary(), computeRegionMinMax(bricked, 8), bricked.layout.gridDims(),
                     32);
    GpuRaycaster raycaster;
    RenderSettings s;
    s.width = s.height = imageSize;
    s.transferFunction = TransferFunction::parse(tf);
    s.countEmptySamples = false;
    Camera camera = Camera::orbit(volume.desc(), 30, 20, 2.2);

    const SkipMethod methods[] = {SkipMethod::None,           SkipMethod::Bricks,
                                  SkipMethod::Occupancy,      SkipMethod::Chebyshev,
                                  SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified};
    struct Row {
        std::vector<double> ms;
        RenderStats stats;
        double emptyFraction = 0;
    };
    std::vector<Row> rows(std::size(methods));
    // Counting samples in empty regions costs a fetch per sample: a separate, untimed pass.
    for (size_t m = 0; m < rows.size(); ++m) {
        s.method = methods[m];
        s.countEmptySamples = true;
        RenderStats st;
        raycaster.render(gpu, &maps, camera, s, &st);
        rows[m].emptyFraction = st.samples ? double(st.samplesEmpty) / double(st.samples) : 0.0;
    }
    s.countEmptySamples = false;
    for (int r = 0; r < rounds + 1; ++r)
        for (size_t m = 0; m < rows.size(); ++m) {
            s.method = methods[m];
            RenderStats st;
            raycaster.render(gpu, &maps, camera, s, &st);
            rows[m].stats = st;
            if (r > 0) rows[m].ms.push_back(st.frameMs);  // round 0 compiles and warms up
        }
    std::vector<uint8_t> occupancy = GpuSkipMaps::download(maps.occupancy());
    double occupied =
        double(std::count(occupancy.begin(), occupancy.end(), 1)) / double(occupancy.size());

    std::printf(
        "# %s, %s (%dx%dx%d), tf %s, %dx%d, step 0.5, B 32, R 8, %d rounds after a warm-up\n",
        context->renderer().c_str(), spec.c_str(), volume.dims().x, volume.dims().y,
        volume.dims().z, tf.c_str(), imageSize, imageSize, rounds);
    std::printf("# regions occupied (min/max, this tf): %.2f%%\n", 100.0 * occupied);
    std::printf(
        "| method | median ms | speed-up vs none | samples/ray | fewer samples vs none | samples "
        "in empty regions | map reads/ray |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    double noneMs = median(rows[0].ms), noneSamples = double(rows[0].stats.samples);
    for (size_t m = 0; m < rows.size(); ++m) {
        const RenderStats& st = rows[m].stats;
        std::printf("| %s | %.1f | %.2fx | %.1f | %.1fx | %.2f%% | %.1f |\n",
                    std::string(skipMethodName(methods[m])).c_str(), median(rows[m].ms),
                    noneMs / median(rows[m].ms), double(st.samples) / double(st.rays),
                    noneSamples / std::max(1.0, double(st.samples)), 100.0 * rows[m].emptyFraction,
                    double(st.mapReads) / double(st.rays));
    }

    // Rebuild after a transfer-function edit: min/max occupancy + isotropic map against the
    // voxel-classified rebuild (which reads every voxel). Each goes through a 1x1 frame: voxel
    // classification reads the volume and the table through the bindings a frame sets up (a bare
    // GpuSkipMaps::rebuild() after a frame finds no table and marks every region empty). The
    // methods alternate, so every frame rebuilds.
    auto rebuildMs = [&](SkipMethod method) {
        RenderSettings t = s;
        t.method = method;
        t.width = t.height = 1;
        RenderStats st;
        raycaster.render(gpu, &maps, camera, t, &st);
        return st.skipmapMs;
    };
    std::vector<double> minMaxMs, anisoMs, voxelMs;
    for (int r = 0; r < rounds + 1; ++r) {
        double a = rebuildMs(SkipMethod::Chebyshev);
        double b = rebuildMs(SkipMethod::ChebyshevAniso);
        double c = rebuildMs(SkipMethod::VoxelClassified);
        if (r > 0) minMaxMs.push_back(a), anisoMs.push_back(b), voxelMs.push_back(c);
    }
    std::printf("\n| skip-map rebuild | median ms | ratio to voxel-classified |\n|---|---|---|\n");
    std::printf("| min/max occupancy + isotropic map | %.2f | %.1fx faster |\n", median(minMaxMs),
                median(voxelMs) / median(minMaxMs));
    std::printf("| min/max occupancy + 8 octant maps | %.2f | %.1fx faster |\n", median(anisoMs),
                median(voxelMs) / median(anisoMs));
    std::printf("| voxel-classified occupancy + isotropic map | %.2f | 1.0x |\n", median(voxelMs));
    std::printf("# skip-map memory: %.2f MiB (with octant maps)\n",
                double(maps.bytes()) / (1024.0 * 1024.0));
    return 0;
} catch (const Error& e) {
    std::fprintf(stderr, "bench_skipping: %s\n", e.what());
    return 1;
}
