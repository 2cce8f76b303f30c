// `brickray bench`: benchmarks that write one CSV each. Every benchmark is one function of its
// options struct, in its own file (bench_accuracy.cpp, bench_first_light.cpp, bench_regions.cpp,
// bench_residency.cpp, bench_skipping.cpp, bench_tf_edit.cpp);
// bench_command.cpp registers each as a CLI11 subcommand of `bench`, so that a new benchmark is
// a struct, a function and one registration. Timings are interleaved: each round runs every
// configuration once, round 0 compiles and warms up, and a figure is the median of the others.
#pragma once

#include <string>
#include <vector>

#include <brickray/raycast/gpu_raycaster.h>

namespace brickray::tools {

/// `brickray bench regions`: frame time, samples per ray, skip-map memory and rebuild time of
/// every method at every region size.
struct RegionsOptions {
    std::string volume, tf = "default", csv;
    std::string name;  ///< the CSV's dataset column (default: the volume)
    int size = 256, rounds = 3;
    std::vector<int> regions{4, 8, 16};
    std::vector<std::string> methods{"none",      "bricks",          "occupancy",
                                     "chebyshev", "chebyshev-aniso", "voxel-classified"};
    std::string orbit = "30,20,2.2";
    double step = 0.5;
};
int benchRegions(const RegionsOptions& options);

/// `brickray bench tf-edit`: time from a transfer-function edit to updated skip maps, for
/// volumes of growing brick count.
struct TfEditOptions {
    std::string csv;
    std::vector<std::string> volumes{"gen:shell:64", "gen:shell:128", "gen:shell:256",
                                     "gen:shell:384"};
    std::string tf = "ramp:0.95:1", tfEdit = "ramp:0.5:1";
    std::vector<std::string> methods{"chebyshev", "chebyshev-aniso", "voxel-classified"};
    int rounds = 5, region = 8;
    double step = 0.5;
};
int benchTfEdit(const TfEditOptions& options);

/// `brickray bench accuracy`: GPU frame time of every method x step x early-termination
/// threshold against the PSNR of its image to the CPU reference at a fine step.
struct AccuracyOptions {
    std::string volume, tf = "default", outDir;
    std::string name;  ///< the CSV's dataset column (default: the volume)
    int size = 256, rounds = 3;
    std::string orbit = "30,20,2.2";
    std::vector<std::string> methods{"none",      "bricks",          "occupancy",
                                     "chebyshev", "chebyshev-aniso", "voxel-classified"};
    std::vector<double> steps{0.25, 0.5, 1.0, 2.0}, erts{1.0, 0.99, 0.95};
    std::vector<int> jitters{0};  ///< 0: lattice from the eye, 1: RenderSettings::jitter
    std::vector<int> shades{0};   ///< 0: unshaded, 1: RenderSettings::shade (and its reference)
    std::vector<double> adaptiveSteps{0.0};  ///< RenderSettings::adaptiveStep values (0: off)
    std::vector<int> preints{0};  ///< 0: classic, 1: RenderSettings::preintegrated (same reference)
    double refStep = 0.125;
    bool exportPeer = false, images = false, reference = true;
    std::string csvName = "accuracy.csv";
    /// A .brk VOLUME streams under these: the GPU budget in MiB and the level-of-detail bias in
    /// levels (as render's).
    double gpuBudgetMiB = 1024.0, lodBias = 0.0;
    int maxFrames = 64;
};
int benchAccuracy(const AccuracyOptions& options);

/// `brickray bench first-light`: frame time of the sampling methods (hardware trilinear, shader
/// trilinear, nearest) on bricks and of one dense texture, and of the CPU reference, with each
/// GPU image's PSNR to the reference, on generated vessels and rock.
struct FirstLightOptions {
    std::string csv;
    int volumeSize = 256, size = 512, rounds = 5;
};
int benchFirstLight(const FirstLightOptions& options);

/// `brickray bench skipping`: frame time, samples per ray and map reads of every method against
/// method none, and the skip-map rebuild of min/max occupancy against the voxel-classified one.
struct SkippingOptions {
    std::string volume, tf = "default", csv;
    int size = 512, rounds = 3;
};
int benchSkipping(const SkippingOptions& options);

/// `brickray bench residency`: one view of a .brk file streamed under each GPU budget from a cold
/// start: frames and seconds to a final (or converged) frame, bytes read against the view's
/// working set, peak accounted GPU bytes against the budget. (Not ResidencyOptions: that is the
/// residency manager's.)
struct ResidencyBenchOptions {
    std::string file, csv;
    int size = 512;
    std::vector<double> budgetsMiB{64, 128, 256, 1024};
    std::string tf = "ramp:0.6:1", orbit = "30,20,1.6";
};
int benchResidency(const ResidencyBenchOptions& options);

// ---- shared by the benchmarks ----------------------------------------------------------------

/// Median, fastest and slowest of the timed rounds.
struct Timing {
    double medianMs = 0, minMs = 0, maxMs = 0;
};
Timing summarize(std::vector<double> ms);

/// Rebuilds `maps` for `settings` through a 1x1 frame of `raycaster` and returns the rebuild time
/// (ms, finished on the GPU; 0 if the maps already matched). Through render(), not rebuild():
/// voxel classification reads the volume and the table through the bindings render() sets up,
/// and after a render the frame's table buffer is gone.
double rebuildThroughFrame(GpuRaycaster& raycaster, const GpuBrickedVolume& volume,
                           GpuSkipMaps& maps, const Camera& camera, RenderSettings settings);

/// Brick edge of the benchmarks' in-memory bricking.
constexpr int kBenchBrickSize = 32;

/// PSNR over the premultiplied RGBA channels (as tests/test_util.cpp compareImages computes it),
/// and the fraction of channels more than 2/255 apart.
struct Accuracy {
    double psnrDb = 0.0, fractionOver2 = 0.0;
    /// PSNR after both images are box-filtered 4 x 4 (NaN unless the size is a multiple of 4):
    /// the error a viewer sees from a few pixels away, where jitter's noise averages out and a
    /// lattice's rings do not.
    double psnrBox4Db = 0.0;
};
Accuracy compareImages(const Image& a, const Image& b);

/// Parses method names; throws InputError naming a bad one.
std::vector<SkipMethod> parseMethods(const std::vector<std::string>& names);
/// Throws InputError unless the CSV's folder exists (checked before the run rather than after
/// minutes of measuring).
void checkCsvFolder(const std::string& csvPath);
/// Throws InputError unless `rounds` >= 1 and the CSV's folder exists.
void checkRunOptions(int rounds, const std::string& csvPath);
/// Throws InputError unless `region` is a region size the ray caster takes (4, 8, 16, 32)
/// dividing `brickSize`; `option` names the option in the message.
void checkRegionSize(int region, int brickSize, const std::string& option);

}  // namespace brickray::tools
