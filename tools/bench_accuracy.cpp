// brickray bench accuracy: speed against accuracy. GPU frame time of every skipping method x
// step x early-termination threshold against the PSNR of its image to the CPU reference renderer
// at a fine step (0.125 voxel by default). Timings are interleaved: each round renders every
// configuration once, and a configuration's figure is the median over rounds (round 0 compiles
// and warms up).
//
// A VOLUME.brk is rendered as the product renders a file larger than memory: streamed through the
// residency manager under --gpu-budget (default 1024 MiB) with levels of detail (--lod-bias), each
// configuration's view streamed until final before it is timed; its reference reads level 0
// brick by brick (BrkLevelVoxels), so an 8 GiB volume needs memory only for the bricks its rays
// reach. PSNR then measures the level-of-detail error too.
//
// OUT/accuracy.csv (--csv names it): one row per configuration, written whole at the end.
// OUT/reference.png: the CPU reference. --export also writes what a peer renderer needs to draw
// the same frame: OUT/volume.raw (u8 when the volume is u8, else f32, x fastest) and
// OUT/peer.json (dims, spacing, origin, transfer-function control points and the data range they
// map to, camera, image size). --images writes each configuration's GPU image as
// OUT/gpu_METHOD_sSTEP_eERT[_jitter][_shaded][_preint].png. --no-reference skips the CPU reference
// (timing only: PSNR 0). PNGs are composited over black. --jitter 0,1 measures every
// configuration with and without RenderSettings::jitter, --shade 0,1 with and without shading
// (against a shaded reference, OUT/reference_shaded.png); the CSV's psnr_box4_db compares both
// images box-filtered 4 x 4, where jitter's noise averages out and a lattice's rings do not.
// --preintegrated 0,1 measures each with and without pre-integration, against the same classic
// reference (the ground truth stays the classic fine step).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/atomic_file.h>
#include <brickray/core/error.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>
#include <brickray/raycast/streaming_render.h>

#include "bench.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

std::string vec3Json(glm::dvec3 v) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "[%.17g, %.17g, %.17g]", v.x, v.y, v.z);
    return buf;
}

/// The volume as raw voxels and the frame's description, for a peer renderer (bench/peer_vtk.py).
void exportForPeer(const AccuracyOptions& o, const DenseVolume& volume, const Camera& camera,
                   const RenderSettings& s) {
    const VolumeDesc& d = volume.desc();
    bool u8 = d.type == VoxelType::U8;
    const std::vector<float>& values = volume.values();
    std::string raw;
    if (u8) {
        raw.resize(values.size());
        for (size_t i = 0; i < values.size(); ++i) raw[i] = char(uint8_t(values[i]));
    } else {
        raw.assign(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    }
    writeFileAtomically(o.outDir + "/volume.raw", raw);
    glm::dvec2 range = transferRange(s.transferFunction, d);
    std::string colors, opacities;
    for (const ColorPoint& c : s.transferFunction.colors)
        colors += std::string(colors.empty() ? "" : ", ") + "[" + std::to_string(c.x) + ", " +
                  std::to_string(c.rgb.r) + ", " + std::to_string(c.rgb.g) + ", " +
                  std::to_string(c.rgb.b) + "]";
    for (const OpacityPoint& p : s.transferFunction.opacities)
        opacities += (opacities.empty() ? "" : ", ") + std::string("[") + std::to_string(p.x) +
                     ", " + std::to_string(p.alpha) + "]";
    std::ostringstream json;
    json << "{\n  \"name\": \"" << o.name << "\",\n  \"raw\": \"volume.raw\",\n  \"type\": \""
         << (u8 ? "u8" : "f32") << "\",\n  \"dims\": [" << d.dims.x << ", " << d.dims.y << ", "
         << d.dims.z << "],\n  \"spacing\": " << vec3Json(d.spacing)
         << ",\n  \"origin\": " << vec3Json(d.origin) << ",\n  \"value_range\": [" << d.valueMin
         << ", " << d.valueMax << "],\n  \"tf_range\": [" << range.x << ", " << range.y
         << "],\n  \"tf_colors\": [" << colors << "],\n  \"tf_opacities\": [" << opacities
         << "],\n  \"eye\": " << vec3Json(camera.eye)
         << ",\n  \"center\": " << vec3Json(camera.center) << ",\n  \"up\": " << vec3Json(camera.up)
         << ",\n  \"fov\": " << camera.fovDegrees << ",\n  \"size\": [" << s.width << ", "
         << s.height
         << "],\n  \"min_spacing\": " << std::min({d.spacing.x, d.spacing.y, d.spacing.z})
         << "\n}\n";
    writeFileAtomically(o.outDir + "/peer.json", json.str());
}

struct Config {
    SkipMethod method;
    double step, ert;
    int jitter, shade, preint;
    double adaptive;  ///< RenderSettings::adaptiveStep (0: off)
    std::vector<double> ms;
    RenderStats stats;
    Accuracy accuracy;
};

std::string imageName(const Config& c) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "gpu_%s_s%g_e%g%s%s%s",
                  std::string(skipMethodName(c.method)).c_str(), c.step, c.ert,
                  c.jitter ? "_jitter" : "", c.shade ? "_shaded" : "", c.preint ? "_preint" : "");
    std::string name = buf;
    if (c.adaptive > 0) {
        std::snprintf(buf, sizeof buf, "_adaptive%g", c.adaptive);
        name += buf;
    }
    return name + ".png";
}

/// The GPU side of the benchmark: every brick resident (a volume read whole), or a .brk file
/// streamed under a budget.
class GpuVolume {
  public:
    virtual ~GpuVolume() = default;
    virtual const VolumeDesc& desc() const = 0;
    virtual GpuSkipMaps& maps() = 0;
    /// A timed frame; `first` streams the view until it is final (not timed by the caller).
    virtual Image render(GpuRaycaster& raycaster, const Camera& camera, RenderSettings s,
                         RenderStats* stats, bool first) = 0;
    virtual std::string describe() const { return ""; }
};

class ResidentVolume : public GpuVolume {
  public:
    explicit ResidentVolume(const DenseVolume& volume)
        : bricked_(brickVolume(volume, 32, 1)),
          gpu_(uploadAll(bricked_, {true, 0})),
          maps_(ShaderLibrary(), computeRegionMinMax(bricked_, 8), bricked_.layout.gridDims(), 32) {
    }
    const VolumeDesc& desc() const override { return bricked_.desc; }
    GpuSkipMaps& maps() override { return maps_; }
    Image render(GpuRaycaster& raycaster, const Camera& camera, RenderSettings s,
                 RenderStats* stats, bool) override {
        return raycaster.render(gpu_, &maps_, camera, s, stats);
    }

  private:
    BrickedVolume bricked_;
    GpuBrickedVolume gpu_;
    GpuSkipMaps maps_;
};

class StreamedVolume : public GpuVolume {
  public:
    StreamedVolume(const BrkFile& file, const AccuracyOptions& o, const RenderSettings& s)
        : file_(file), o_(o) {
        ResidencyOptions r;
        r.gpuBudget = uint64_t(o.gpuBudgetMiB * double(1 << 20));
        r.lodBias = lodFactor(o.lodBias);
        streaming_ = openStreaming(file, std::make_shared<BrkFileReader>(file), s, r);
    }
    const VolumeDesc& desc() const override { return file_.metadata().desc; }
    GpuSkipMaps& maps() override { return *streaming_.maps; }
    Image render(GpuRaycaster& raycaster, const Camera& camera, RenderSettings s,
                 RenderStats* stats, bool first) override {
        s.regionSize = streaming_.regionSize;
        ResidencyManager& residency = *streaming_.residency;
        if (first) {
            StreamedFrame f = renderStreaming(residency, raycaster, streaming_.maps.get(), camera,
                                              s, o_.maxFrames);
            if (!f.final)
                throw InputError(file_.path() + ": not final after " + std::to_string(f.frames) +
                                 " frames (level shift " + std::to_string(f.report.levelShift) +
                                 "): raise --gpu-budget");
            bricks_ = std::max<uint64_t>(bricks_, f.report.bricksResident);
        }
        residency.beginFrame();
        Image image = raycaster.render(residency.volume(), streaming_.maps.get(), camera, s, stats);
        residency.endFrame(true);
        return image;
    }
    std::string describe() const override {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      ", streamed under %.0f MiB (lod bias %g, up to %llu bricks resident)",
                      o_.gpuBudgetMiB, o_.lodBias, (unsigned long long)bricks_);
        return buf;
    }

  private:
    const BrkFile& file_;
    const AccuracyOptions& o_;
    StreamingVolume streaming_;
    uint64_t bricks_ = 0;
};

}  // namespace

int benchAccuracy(const AccuracyOptions& o) {
    checkRunOptions(o.rounds, "");
    if (!std::filesystem::is_directory(o.outDir))
        throw InputError("--out " + o.outDir + ": directory does not exist");
    std::vector<SkipMethod> methods = parseMethods(o.methods);
    auto context = gl::Context::createHeadless(false);
    RenderSettings s;
    s.width = s.height = o.size;
    s.transferFunction = TransferFunction::parse(o.tf);
    bool brk = std::filesystem::path(o.volume).extension() == ".brk";
    std::unique_ptr<BrkFile> file;
    std::unique_ptr<VoxelSource> voxels;
    DenseVolume volume;
    std::unique_ptr<GpuVolume> gpu;
    if (brk) {
        file = std::make_unique<BrkFile>(o.volume);
        voxels = std::make_unique<BrkLevelVoxels>(*file, 0);
        gpu = std::make_unique<StreamedVolume>(*file, o, s);
        if (o.exportPeer) throw InputError("--export needs a volume read whole, not " + o.volume);
    } else {
        volume = readWholeVolume(o.volume);
        voxels = std::make_unique<DenseVoxels>(volume);
        gpu = std::make_unique<ResidentVolume>(volume);
    }
    const VolumeDesc& desc = gpu->desc();
    GpuRaycaster raycaster;
    Camera camera = Camera::parseOrbit(o.orbit, desc);

    RenderSettings ref = s;
    ref.stepVoxels = o.refStep;
    ref.earlyTermination = 1.0;
    RenderStats refStats;
    Image references[2];  // unshaded, shaded (each only if asked for)
    for (int shade : o.shades)
        if (o.reference) {
            ref.shade = shade != 0;
            references[shade] = renderReference(*voxels, camera, ref, {}, &refStats);
            writeImage(references[shade],
                       o.outDir + (shade ? "/reference_shaded.png" : "/reference.png"));
        }
    if (o.exportPeer) exportForPeer(o, volume, camera, s);

    std::vector<Config> configs;
    for (SkipMethod m : methods)
        for (double step : o.steps)
            for (double ert : o.erts)
                for (int jitter : o.jitters)
                    for (int shade : o.shades)
                        for (int preint : o.preints)
                            for (double adaptive : o.adaptiveSteps)
                                // Adaptive steps and pre-integration exclude each other.
                                if (!(preint && adaptive > 0))
                                    configs.push_back({m,
                                                       step,
                                                       ert,
                                                       jitter,
                                                       shade,
                                                       preint,
                                                       adaptive,
                                                       {},
                                                       {},
                                                       {}});
    for (int r = 0; r < o.rounds + 1; ++r)
        for (Config& c : configs) {
            s.method = c.method, s.stepVoxels = c.step, s.earlyTermination = c.ert;
            s.jitter = c.jitter != 0, s.shade = c.shade != 0, s.preintegrated = c.preint != 0;
            s.adaptiveStep = c.adaptive;
            RenderStats st;
            Image image = gpu->render(raycaster, camera, s, &st, r == 0);
            c.stats = st;
            if (r > 0) c.ms.push_back(st.frameMs);  // round 0 compiles and warms up
            if (r == 0) {
                if (o.reference)
                    c.accuracy = compareImages(  // llvmpipe is deterministic: once is enough
                        image, references[c.shade]);
                if (o.images) writeImage(image, o.outDir + "/" + imageName(c));
            }
        }

    std::vector<uint8_t> occupancy = GpuSkipMaps::download(gpu->maps().occupancy());
    double occupied =
        double(std::count(occupancy.begin(), occupancy.end(), 1)) / double(occupancy.size());

    std::string csvPath = o.outDir + "/" + o.csvName;
    std::string text;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "# %s, %s (%dx%dx%d), tf %s, %dx%d, orbit %s, reference step %g (%.0f ms), %d "
                  "rounds, %.2f%% of regions occupied%s\n",
                  context->renderer().c_str(), o.volume.c_str(), desc.dims.x, desc.dims.y,
                  desc.dims.z, o.tf.c_str(), o.size, o.size, o.orbit.c_str(), o.refStep,
                  refStats.frameMs, o.rounds, 100.0 * occupied, gpu->describe().c_str());
    text += line;
    text +=
        "dataset,method,step,ert,median_ms,min_ms,max_ms,samples_per_ray,psnr_db,fraction_over_2,"
        "jitter,psnr_box4_db,shade,preint,adaptive\n";
    for (const Config& c : configs) {
        Timing t = summarize(c.ms);
        std::snprintf(line, sizeof line,
                      "%s,%s,%g,%g,%.2f,%.2f,%.2f,%.2f,%.3f,%.6f,%d,%.3f,%d,%d,%g\n",
                      o.name.c_str(), std::string(skipMethodName(c.method)).c_str(), c.step, c.ert,
                      t.medianMs, t.minMs, t.maxMs, double(c.stats.samples) / double(c.stats.rays),
                      c.accuracy.psnrDb, c.accuracy.fractionOver2, c.jitter, c.accuracy.psnrBox4Db,
                      c.shade, c.preint, c.adaptive);
        text += line;
    }
    text.pop_back();  // writeTextFile ends the last line
    writeTextFile(csvPath, text);
    std::printf("%s: %zu configurations, %d rounds, reference %.0f ms -> %s\n", o.name.c_str(),
                configs.size(), o.rounds, refStats.frameMs, csvPath.c_str());
    return 0;
}

}  // namespace brickray::tools
