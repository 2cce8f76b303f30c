// brickray bench BENCHMARK ...: registers each benchmark of bench.h as a subcommand of `bench`
// and runs the one given. Also the helpers the benchmarks share.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <brickray/core/error.h>

#include "bench.h"
#include "commands.h"

namespace brickray::tools {

Timing summarize(std::vector<double> ms) {
    BR_CHECK(!ms.empty());
    std::sort(ms.begin(), ms.end());
    return {ms[ms.size() / 2], ms.front(), ms.back()};
}

namespace {

/// PSNR over every channel (in 1/255) and the fraction of channels more than 2/255 apart.
std::pair<double, double> psnrAndOver(const Image& a, const Image& b) {
    BR_CHECK_EQ(a.pixels.size(), b.pixels.size());
    double sumSq = 0.0;
    size_t over = 0, n = a.pixels.size() * 4;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 4; ++c) {
            double e = std::abs(double(a.pixels[i][c]) - double(b.pixels[i][c])) * 255.0;
            sumSq += e * e;
            over += e > 2.0;
        }
    double mse = sumSq / double(n);
    return {mse == 0.0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / mse),
            double(over) / double(n)};
}

}  // namespace

Accuracy compareImages(const Image& a, const Image& b) {
    auto [psnr, over] = psnrAndOver(a, b);
    double box4 = NAN;
    if (a.width % 4 == 0 && a.height % 4 == 0)
        box4 = psnrAndOver(downsampleBox(a, 4), downsampleBox(b, 4)).first;
    return {psnr, over, box4};
}

std::vector<SkipMethod> parseMethods(const std::vector<std::string>& names) {
    if (names.empty()) throw InputError("--methods: no method given");
    std::vector<SkipMethod> methods;
    for (const std::string& name : names) methods.push_back(parseSkipMethod(name));
    return methods;
}

double rebuildThroughFrame(GpuRaycaster& raycaster, const GpuBrickedVolume& volume,
                           GpuSkipMaps& maps, const Camera& camera, RenderSettings settings) {
    settings.width = settings.height = 1;
    RenderStats stats;
    raycaster.render(volume, &maps, camera, settings, &stats);
    return stats.skipmapMs;
}

void checkCsvFolder(const std::string& csvPath) {
    std::filesystem::path folder = std::filesystem::path(csvPath).parent_path();
    if (!folder.empty() && !std::filesystem::is_directory(folder))
        throw InputError("--csv " + csvPath + ": directory does not exist");
}

void checkRunOptions(int rounds, const std::string& csvPath) {
    if (rounds < 1) throw InputError("--rounds must be at least 1");
    checkCsvFolder(csvPath);
}

void checkRegionSize(int region, int brickSize, const std::string& option) {
    bool supported = region == 4 || region == 8 || region == 16 || region == 32;
    if (!supported || brickSize % region != 0)
        throw InputError(option + " " + std::to_string(region) +
                         ": a region size must be 4, 8, 16 or 32 and divide the brick size " +
                         std::to_string(brickSize));
}

namespace {

Command addRegionsCommand(CLI::App& bench) {
    auto o = std::make_shared<RegionsOptions>();
    CLI::App* cmd = bench.add_subcommand(
        "regions",
        "Region size sweep: frame time, samples per ray, skip-map memory and rebuild time of "
        "every method at every region size (bricks of 32)");
    cmd->add_option("VOLUME", o->volume, "volume file or gen:NAME:SIZE (as render --volume)")
        ->required();
    cmd->add_option("--tf", o->tf, "transfer function (as render --tf)")->capture_default_str();
    cmd->add_option("--csv", o->csv, "output CSV, one row per region size x method")->required();
    cmd->add_option("--name", o->name, "the CSV's dataset column (default: VOLUME)");
    cmd->add_option("--size", o->size, "image edge in pixels (square)")->capture_default_str();
    cmd->add_option("--rounds", o->rounds, "timed rounds after the warm-up")->capture_default_str();
    cmd->add_option("--regions", o->regions, "region sizes, comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--methods", o->methods, "skipping methods, comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--orbit", o->orbit, "camera AZ,EL,DIST (as render --orbit)")
        ->capture_default_str();
    cmd->add_option("--step", o->step, "sample spacing in voxels")->capture_default_str();
    return [o] { return benchRegions(*o); };
}

Command addTfEditCommand(CLI::App& bench) {
    auto o = std::make_shared<TfEditOptions>();
    CLI::App* cmd = bench.add_subcommand(
        "tf-edit",
        "Transfer-function edit latency: time from an edit to updated skip maps, per method, "
        "for volumes of growing brick count");
    cmd->add_option("--csv", o->csv, "output CSV, one row per volume x method")->required();
    cmd->add_option("--volumes", o->volumes, "volumes, comma-separated (as render --volume)")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--tf", o->tf, "transfer function before the edit")->capture_default_str();
    cmd->add_option("--tf-edit", o->tfEdit, "transfer function after the edit (edits alternate)")
        ->capture_default_str();
    cmd->add_option("--methods", o->methods, "skipping methods, comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--rounds", o->rounds, "timed rounds (two edits each) after the warm-up")
        ->capture_default_str();
    cmd->add_option("--region", o->region, "skip-map region edge in voxels")->capture_default_str();
    cmd->add_option("--step", o->step, "sample spacing in voxels (the table's opacity correction)")
        ->capture_default_str();
    return [o] { return benchTfEdit(*o); };
}

/// A comma-separated list of 0 and 1: each configuration without and with an option.
void addToggleList(CLI::App* cmd, const std::string& name, std::vector<int>& values,
                   const std::string& help) {
    cmd->add_option(name, values, help)
        ->delimiter(',')
        ->check(CLI::IsMember({0, 1}))
        ->capture_default_str();
}

Command addAccuracyCommand(CLI::App& bench) {
    auto o = std::make_shared<AccuracyOptions>();
    CLI::App* cmd = bench.add_subcommand(
        "accuracy",
        "Speed against accuracy: frame time of every method x step x early-termination threshold "
        "against the PSNR of its image to the CPU reference at a fine step (a .brk file streams "
        "under --gpu-budget with levels of detail)");
    cmd->add_option("VOLUME", o->volume, "FILE.brk, a volume file or gen:NAME:SIZE")->required();
    cmd->add_option("--tf", o->tf, "transfer function (as render --tf)")->capture_default_str();
    cmd->add_option("--out", o->outDir, "output folder (CSV, reference.png, --images, --export)")
        ->required();
    cmd->add_option("--csv", o->csvName, "the CSV's name in --out")->capture_default_str();
    cmd->add_option("--name", o->name, "the CSV's dataset column (default: VOLUME)");
    cmd->add_option("--size", o->size, "image edge in pixels (square)")->capture_default_str();
    cmd->add_option("--rounds", o->rounds, "timed rounds after the warm-up")->capture_default_str();
    cmd->add_option("--orbit", o->orbit, "camera AZ,EL,DIST (as render --orbit)")
        ->capture_default_str();
    cmd->add_option("--methods", o->methods, "skipping methods, comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--steps", o->steps, "sample spacings in voxels, comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--erts", o->erts, "early-termination thresholds (1: off), comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    addToggleList(cmd, "--jitter", o->jitters,
                  "0 (lattice from the eye), 1 (jittered, as render --jitter) or 0,1");
    addToggleList(cmd, "--shade", o->shades,
                  "0 (unshaded), 1 (shaded DVR, as render --shade, against a shaded reference) "
                  "or 0,1");
    addToggleList(cmd, "--preintegrated", o->preints,
                  "0 (classic), 1 (pre-integrated, as render --preintegrated, against the same "
                  "classic reference) or 0,1");
    cmd->add_option("--adaptive-steps", o->adaptiveSteps,
                    "opacity bounds for render --adaptive-step, comma-separated (0: off; not "
                    "combined with --preintegrated 1)")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--ref-step", o->refStep, "the reference's sample spacing in voxels")
        ->capture_default_str();
    cmd->add_flag("--export", o->exportPeer,
                  "also write volume.raw and peer.json for a peer renderer (bench/peer.sh)");
    cmd->add_flag("--images", o->images, "write every configuration's GPU image");
    cmd->add_flag_callback(
        "--no-reference", [o] { o->reference = false; },
        "skip the CPU reference (timing only; PSNR 0)");
    cmd->add_option("--gpu-budget", o->gpuBudgetMiB, "MiB: the budget a .brk file streams under")
        ->capture_default_str();
    cmd->add_option("--lod-bias", o->lodBias,
                    "a .brk file's level-of-detail bias in levels (as render)")
        ->capture_default_str();
    cmd->add_option("--max-frames", o->maxFrames, "frames a .brk view may take to become final")
        ->capture_default_str();
    return [o] {
        if (o->name.empty()) o->name = o->volume;
        return benchAccuracy(*o);
    };
}

Command addFirstLightCommand(CLI::App& bench) {
    auto o = std::make_shared<FirstLightOptions>();
    CLI::App* cmd = bench.add_subcommand("first-light",
                                         "Sampling methods: frame time of hardware trilinear, "
                                         "shader trilinear and nearest on bricks "
                                         "and of one dense texture, and PSNR of each to the CPU "
                                         "reference (generated vessels, rock)");
    cmd->add_option("--csv", o->csv, "output CSV, one row per volume x method")->required();
    cmd->add_option("--volume-size", o->volumeSize, "edge of the generated volumes in voxels")
        ->capture_default_str();
    cmd->add_option("--size", o->size, "image edge in pixels (square)")->capture_default_str();
    cmd->add_option("--rounds", o->rounds, "timed rounds after the warm-up")->capture_default_str();
    return [o] { return benchFirstLight(*o); };
}

Command addSkippingCommand(CLI::App& bench) {
    auto o = std::make_shared<SkippingOptions>();
    CLI::App* cmd = bench.add_subcommand(
        "skipping",
        "Empty-space skipping: every method against none (frame time, samples, map reads, samples "
        "in empty regions) and the skip-map rebuild of min/max against voxel-classified occupancy");
    cmd->add_option("VOLUME", o->volume, "volume file or gen:NAME:SIZE (as render --volume)")
        ->required();
    cmd->add_option("--tf", o->tf, "transfer function (as render --tf)")->capture_default_str();
    cmd->add_option("--csv", o->csv, "output CSV, one row per method")->required();
    cmd->add_option("--size", o->size, "image edge in pixels (square)")->capture_default_str();
    cmd->add_option("--rounds", o->rounds, "timed rounds after the warm-up")->capture_default_str();
    return [o] { return benchSkipping(*o); };
}

Command addResidencyCommand(CLI::App& bench) {
    auto o = std::make_shared<ResidencyBenchOptions>();
    CLI::App* cmd = bench.add_subcommand(
        "residency",
        "GPU budget sweep: one view of a .brk file streamed from a cold start under each budget "
        "(frames and seconds to a final frame, bytes read against the working set, peak GPU "
        "bytes)");
    cmd->add_option("FILE", o->file, "the .brk file")->required();
    cmd->add_option("--csv", o->csv, "output CSV, one row per budget")->required();
    cmd->add_option("--size", o->size, "image edge in pixels (square)")->capture_default_str();
    cmd->add_option("--budgets", o->budgetsMiB, "GPU budgets in MiB, comma-separated")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--tf", o->tf, "transfer function (as render --tf)")->capture_default_str();
    cmd->add_option("--orbit", o->orbit, "camera AZ,EL,DIST (as render --orbit)")
        ->capture_default_str();
    return [o] { return benchResidency(*o); };
}

}  // namespace

Command addBenchCommand(CLI::App& app) {
    CLI::App* bench = app.add_subcommand("bench", "Benchmarks that write CSV (see bench/)");
    bench->require_subcommand(1);
    // One entry per benchmark; the one named on the command line runs (as in main.cpp).
    std::map<std::string, Command> benchmarks = {
        {"accuracy", addAccuracyCommand(*bench)}, {"first-light", addFirstLightCommand(*bench)},
        {"regions", addRegionsCommand(*bench)},   {"residency", addResidencyCommand(*bench)},
        {"skipping", addSkippingCommand(*bench)}, {"tf-edit", addTfEditCommand(*bench)}};
    return [bench, benchmarks] {
        for (CLI::App* sub : bench->get_subcommands()) return benchmarks.at(sub->get_name())();
        return 2;  // unreachable: CLI11 requires one subcommand
    };
}

}  // namespace brickray::tools
