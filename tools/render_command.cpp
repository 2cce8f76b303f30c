// brickray render: builds the volume, bricks it in memory, uploads every brick and renders one
// frame with the GPU ray caster (or the CPU reference with --reference); or a sequence of
// frames (--camera-path, --orbit-frames) from the one upload, to numbered images.
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/generators.h>
#include <brickray/bricking/readers.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/core/image.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>
#include <brickray/raycast/streaming_render.h>

#if BRICKRAY_HAVE_MPI
#include <brickray/distributed/mpi_render.h>
#endif

#include "commands.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

/// The shared options (volume, tf, step, method, mode, iso, region, brick size, background, LOD
/// bias) and render's own.
struct RenderOptions : RenderInputOptions {
    std::string tf2d;
    std::string camera, orbit;
    std::string cameraPath;
    int frames = 0, orbitFrames = 0;
    std::string size = "512x512";
    std::string interp = "linear";
    std::string out = "brickray.png";
    std::string statsJson;
    bool profile = false;  ///< RenderSettings::profile
    double ert = 1.0;
    bool reference = false;
    double gpuBudget = 0;  // MiB; 0: every brick resident
    double uploadBudget = 64, hostBudget = 0;
    int maxFrames = 100;
    int supersample = 1;              ///< N x N rays per pixel, box-filtered
    std::string composite = "exact";  ///< under mpirun: how DVR parts are put together
};

/// The cameras of the frames to render: a camera path sampled into --frames, a full azimuth
/// orbit of --orbit-frames from the --orbit start (or the default), or one camera.
std::vector<Camera> frameCameras(const RenderOptions& o, const VolumeDesc& desc) {
    if (!o.cameraPath.empty()) return CameraPath::readJson(o.cameraPath).sample(o.frames);
    Camera start = parseCamera(o.camera, o.orbit, desc);
    if (o.orbitFrames == 0) return {start};  // --orbit-frames excludes --camera
    // Recover azimuth, elevation and distance of the orbit camera (its centre is the volume's).
    glm::dvec3 ext = desc.extent(), off = start.eye - start.center;
    double largest = std::max(ext.x, std::max(ext.y, ext.z)), r = glm::length(off);
    const double degrees = 180.0 / 3.14159265358979323846;
    double az = std::atan2(off.y, off.x) * degrees, el = std::asin(off.z / r) * degrees;
    std::vector<Camera> cameras;
    for (int i = 0; i < o.orbitFrames; ++i)
        cameras.push_back(Camera::orbit(desc, az + 360.0 * i / o.orbitFrames, el, r / largest));
    return cameras;
}

/// --out for frame `frame`: its %0Nd pattern replaced by the number. More than one frame needs
/// the pattern, so that frames do not overwrite each other.
std::string framePath(const std::string& out, int frame, int frames) {
    // The first "%0" followed by digits (the first not 0) and "d" (no std::regex: GCC 12 warns
    // inside it at -O1, and warnings are errors).
    for (size_t start = out.find("%0"); start != std::string::npos;
         start = out.find("%0", start + 1)) {
        size_t end = start + 2;
        while (end < out.size() && std::isdigit(static_cast<unsigned char>(out[end]))) ++end;
        if (end == start + 2 || out[start + 2] == '0' || end >= out.size() || out[end] != 'd')
            continue;
        char number[32];
        std::snprintf(number, sizeof number, out.substr(start, end + 1 - start).c_str(), frame);
        return out.substr(0, start) + number + out.substr(end + 1);
    }
    if (frames > 1)
        throw InputError("--out '" + out + "' needs a frame-number pattern such as %04d to write " +
                         std::to_string(frames) + " frames");
    return out;
}

/// Writes the frame; with --supersample N the frame was rendered N times larger and is
/// box-filtered here (depth: the nearest hit of each block).
void writeOutputs(const std::string& out, const RenderSettings& settings, const Image& rendered,
                  const std::vector<float>& renderedDepth, glm::vec3 background, int supersample) {
    Image image = supersample > 1 ? downsampleBox(rendered, supersample) : rendered;
    // An isosurface written to EXR carries its depth (world distance from the eye) as Z.
    bool withDepth =
        settings.mode == RenderMode::Iso && std::filesystem::path(out).extension() == ".exr";
    if (withDepth)
        writeImageWithDepth(image,
                            supersample > 1 ? downsampleDepth(renderedDepth, rendered.width,
                                                              rendered.height, supersample)
                                            : renderedDepth,
                            out);
    else
        writeImage(image, out, background);
}

uint64_t mebibytes(double mib, const char* option) {
    if (!(mib >= 0) || mib > 1e9) throw InputError(std::string(option) + " must be a size in MiB");
    return uint64_t(mib * double(1 << 20));
}

/// --gpu-budget: frames streamed from the .brk file until one is final (or --max-frames).
int runStreaming(const RenderOptions& o, RenderSettings settings, glm::vec3 background) {
    if (!isBrkFile(o.volume))
        throw InputError(
            o.volume +
            ": --gpu-budget streams a .brk file; brick the volume first (brickray brick)");
    if (o.maxFrames < 1) throw InputError("--max-frames must be at least 1");
    const double lod = lodFactor(o.lodBias);
    auto opened = std::chrono::steady_clock::now();
    BrkFile file(o.volume);
    const double fileMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - opened)
            .count();
    auto context = gl::Context::createHeadless(false);
    ResidencyOptions options;
    options.gpuBudget = mebibytes(o.gpuBudget, "--gpu-budget");
    options.uploadBudget = std::max<uint64_t>(mebibytes(o.uploadBudget, "--upload-budget"), 1);
    options.hostBudget = mebibytes(o.hostBudget, "--host-budget");
    options.linearFilter = usesHardwareFilter(settings.interpolation);
    options.lodBias = lod;
    StreamingVolume streaming =
        openStreaming(file, std::make_shared<BrkFileReader>(file), settings, options);
    if (!streaming.residency->poolNote().empty())
        std::fprintf(stderr, "brickray: %s\n", streaming.residency->poolNote().c_str());
    if (streaming.regionSize != settings.regionSize)
        std::fprintf(stderr,
                     "brickray: skip-map regions of %d voxels, so that the maps fit an eighth of "
                     "the budget\n",
                     streaming.regionSize);
    settings.regionSize = streaming.regionSize;
    std::vector<Camera> cameras = frameCameras(o, file.desc(0));
    const int frames = int(cameras.size());
    framePath(o.out, 0, frames);  // reject a missing pattern before rendering
    GpuRaycaster raycaster;
    StreamedFrame frame;
    for (int f = 0; f < frames; ++f) {
        // Each view streams until it is final; a new view may fit where the last did not.
        streaming.residency->resetLevelShift();
        frame = renderStreaming(*streaming.residency, raycaster, streaming.maps.get(),
                                cameras[size_t(f)], settings, o.maxFrames);
        if (!frame.final)
            std::fprintf(stderr, "brickray: not final after %d frames: %s\n", frame.frames,
                         frame.report.levelShift > 0
                             ? ("the view's working set does not fit the budget; drawn " +
                                std::to_string(frame.report.levelShift) + " level(s) coarser")
                                   .c_str()
                             : "bricks still missing (raise --max-frames or --upload-budget)");
        std::string out = framePath(o.out, f, frames);
        writeOutputs(out, settings, frame.image, frame.depth, background, o.supersample);
        std::printf("%s\n", std::filesystem::absolute(out).string().c_str());
    }
    if (!o.statsJson.empty()) {
        std::string json = streamedStatsJson(frame, *streaming.residency, &streaming, fileMs);
        json.pop_back();  // the closing brace: the process's allocator setting joins the stats
        json += std::string(", \"malloc_huge_pages\": ") + (mallocHugePages() ? "true" : "false");
        writeTextFile(o.statsJson, json + "}");
    }
    return 0;
}

#if BRICKRAY_HAVE_MPI
/// Under mpirun with more than one process: each process streams its part of the k-d split of
/// the .brk file under its own --gpu-budget, and rank 0 writes the composited frames and stats.
int runDistributed(const RenderOptions& o, RenderSettings settings, glm::vec3 background) {
    if (!isBrkFile(o.volume))
        throw InputError(o.volume +
                         ": mpirun renders a .brk file; brick the volume first (brickray brick)");
    if (o.reference) throw InputError("--reference renders in one process; run it without mpirun");
    if (o.maxFrames < 1) throw InputError("--max-frames must be at least 1");
    const CompositeMode mode = parseCompositeMode(o.composite);
    const bool root = MpiSession::rank() == 0;
    BrkFile file(o.volume);
    auto context = gl::Context::createHeadless(false);
    ResidencyOptions options;
    // Every process streams its own part; with no budget given, each gets 1 GiB.
    options.gpuBudget = o.gpuBudget > 0 ? mebibytes(o.gpuBudget, "--gpu-budget") : (1ull << 30);
    options.uploadBudget = std::max<uint64_t>(mebibytes(o.uploadBudget, "--upload-budget"), 1);
    options.hostBudget = mebibytes(o.hostBudget, "--host-budget");
    options.linearFilter = usesHardwareFilter(settings.interpolation);
    options.lodBias = lodFactor(o.lodBias);
    DistributedRenderer renderer(MPI_COMM_WORLD, file, std::make_shared<BrkFileReader>(file),
                                 settings, options, mode);
    std::vector<Camera> cameras = frameCameras(o, file.desc(0));
    const int frames = int(cameras.size());
    framePath(o.out, 0, frames);  // reject a missing pattern before rendering
    PartResult frame;
    for (int f = 0; f < frames; ++f) {
        frame = renderer.render(cameras[size_t(f)], o.maxFrames);
        if (!root) continue;
        for (size_t r = 0; r < renderer.rankStats().size(); ++r)
            if (!renderer.rankStats()[r].final)
                std::fprintf(stderr,
                             "brickray: rank %zu's part is not final (raise --max-frames, "
                             "--upload-budget or --gpu-budget)\n",
                             r);
        std::string out = framePath(o.out, f, frames);
        writeOutputs(out, settings, frame.image, frame.depth, background, o.supersample);
        std::printf("%s\n", std::filesystem::absolute(out).string().c_str());
    }
    if (root && !o.statsJson.empty())
        writeTextFile(o.statsJson, distributedStatsJson(frame, renderer));
    return 0;
}
#endif

/// Renders every camera's frame with `render` and writes it (numbered when there are more than
/// one), then the stats of the last frame.
using FrameRenderer = std::function<Image(const Camera&, RenderStats*, std::vector<float>*)>;
int writeFrames(const RenderOptions& o, const RenderSettings& settings, glm::vec3 background,
                const std::vector<Camera>& cameras, const FrameRenderer& render) {
    const int frames = int(cameras.size());
    framePath(o.out, 0, frames);  // reject a missing pattern before rendering
    RenderStats stats;            // of the last frame
    std::vector<float> depth;
    for (int f = 0; f < frames; ++f) {
        Image image = render(cameras[size_t(f)], &stats, &depth);
        std::string out = framePath(o.out, f, frames);
        writeOutputs(out, settings, image, depth, background, o.supersample);
        std::printf("%s\n", std::filesystem::absolute(out).string().c_str());
    }
    if (!o.statsJson.empty()) writeTextFile(o.statsJson, statsJson(stats));
    return 0;
}

/// --reference: the CPU oracle reads the voxels directly; a .brk file brick by brick as its rays
/// reach them (BrkLevelVoxels), so a file larger than memory renders too.
int runReference(const RenderOptions& o, const RenderSettings& settings, glm::vec3 background) {
    std::unique_ptr<BrkFile> file;
    DenseVolume dense;
    std::unique_ptr<VoxelSource> voxels;
    if (isBrkFile(o.volume)) {
        file = std::make_unique<BrkFile>(o.volume);
        voxels = std::make_unique<BrkLevelVoxels>(*file, 0);
    } else {
        dense = readWholeVolume(o.volume, o.readerOptions());
        voxels = std::make_unique<DenseVoxels>(dense);
    }
    return writeFrames(o, settings, background, frameCameras(o, voxels->desc()),
                       [&](const Camera& camera, RenderStats* stats, std::vector<float>* depth) {
                           return renderReference(*voxels, camera, settings, {}, stats, depth);
                       });
}

int run(const RenderOptions& o) {
    RenderSettings settings;
    glm::ivec2 size = parseSize(o.size);
    if (o.supersample < 1 || o.supersample > 16)
        throw InputError("--supersample must be 1 to 16 rays per pixel and axis");
    if (int64_t(size.x) * o.supersample > 16384 || int64_t(size.y) * o.supersample > 16384)
        throw InputError("--size " + o.size + " with --supersample " +
                         std::to_string(o.supersample) + " renders over 16384 pixels per axis");
    // N x N rays per pixel: the frame is rendered N times larger (each ray with its own, N times
    // smaller, footprint) and box-filtered when written.
    settings.width = size.x * o.supersample, settings.height = size.y * o.supersample;
    settings.interpolation = parseInterpolation(o.interp);
    applyRenderInputs(o, settings);
    if (!o.tf2d.empty()) settings.transferFunction2D = TransferFunction2D::readJson(o.tf2d);
    settings.earlyTermination = o.ert;
    // The empty-sample count is a fetch of its own per sample: not in a profile of the frame.
    settings.countEmptySamples = !o.statsJson.empty() && !o.profile;
    settings.profile = o.profile;
    if (o.profile && o.statsJson.empty())
        throw InputError("--profile writes its shares into --stats-json: give one");
    validate(settings);
    if (o.brickSize % o.region != 0)
        throw InputError("--region " + std::to_string(o.region) + " must divide --brick-size " +
                         std::to_string(o.brickSize));
    glm::vec3 background = parseColor(o.background);
#if BRICKRAY_HAVE_MPI
    if (MpiSession::size() > 1) return runDistributed(o, settings, background);
#endif
    if (o.gpuBudget > 0 && !o.reference) return runStreaming(o, settings, background);

    if (o.reference) return runReference(o, settings, background);

    LoadedVolume volume = loadVolumeForRegion(o.volume, o.brickSize, o.region, o.readerOptions());
    // One upload and one set of skip maps serve every frame.
    auto context = gl::Context::createHeadless(false);
    GpuBrickedVolume gpu =
        uploadAll(volume.bricked, {usesHardwareFilter(settings.interpolation), 0});
    GpuSkipMaps maps(ShaderLibrary(), volume.regions, volume.bricked.layout.gridDims(),
                     volume.bricked.layout.brickSize);
    GpuRaycaster raycaster;
    return writeFrames(o, settings, background, frameCameras(o, volume.desc),
                       [&](const Camera& camera, RenderStats* stats, std::vector<float>* depth) {
                           return raycaster.render(gpu, &maps, camera, settings, stats, depth);
                       });
}

}  // namespace

Command addRenderCommand(CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "Render one image of a volume");
    cmd->add_option("--volume", o->volume,
                    "FILE.brk, a volume file (raw needs brick first), or gen:NAME[:SIZE] (shell, "
                    "rock, vessels, sphere, ramp)")
        ->capture_default_str();
    addRenderInputOptions(*cmd, *o);
    // Exclusive with --tf: a frame classifies with one table, and saying both is a mistake.
    cmd->add_option("--tf2d", o->tf2d,
                    "2D transfer function (value x gradient magnitude) JSON file, DVR only: "
                    "{\"widgets\":[{\"value\":[lo,hi],\"gradient\":[lo,hi],\"color\":[r,g,b],"
                    "\"opacity\":a}],"
                    "\"range\":[lo,hi],\"gradientMax\":G}")
        ->excludes("--tf");
    auto* camera =
        cmd->add_option("--camera", o->camera, "eye=X,Y,Z,center=X,Y,Z,up=X,Y,Z,fov=DEG");
    auto* orbit =
        cmd->add_option("--orbit", o->orbit,
                        "AZ,EL,DIST: degrees, and distance in units of the largest extent")
            ->excludes(camera);
    auto* path =
        cmd->add_option("--camera-path", o->cameraPath,
                        "camera keyframes JSON {\"keyframes\":[{\"time\":T,\"eye\":[x,y,z],"
                        "\"center\":[x,y,z],\"up\":[x,y,z],\"fov\":DEG},...]}, interpolated "
                        "linearly; renders --frames frames from the first time to the last")
            ->excludes(camera)
            ->excludes(orbit);
    cmd->add_option("--frames", o->frames, "number of frames of --camera-path (--out needs %04d)")
        ->check(CLI::Range(1, 1000000))
        ->needs(path);
    path->needs("--frames");
    cmd->add_option(
           "--orbit-frames", o->orbitFrames,
           "render N frames of a full 360-degree azimuth orbit from the --orbit (or default) "
           "camera; --out needs a frame-number pattern such as %04d")
        ->check(CLI::Range(1, 1000000))
        ->excludes(camera)
        ->excludes(path);
    cmd->add_option("--size", o->size, "image size WxH")->capture_default_str();
    cmd->add_option("--interp", o->interp,
                    "linear (hardware trilinear), linear-exact (shader trilinear) or nearest")
        ->capture_default_str();
    cmd->add_option("--out", o->out, "output image (.png or .exr); %04d (any %0Nd) numbers frames")
        ->capture_default_str();
    cmd->add_option("--stats-json", o->statsJson,
                    "write frame statistics (of the last frame) as a JSON object");
    cmd->add_flag("--profile", o->profile,
                  "with --stats-json: where the frame's time goes, from the shader's clock "
                  "(ARB_shader_clock): shares of ray set-up, skip tests, samples, classification "
                  "and compositing, and the ray's end (the clock reads slow the frame a little)");
    cmd->add_option("--background", o->background, "PNG background colour R,G,B")
        ->capture_default_str();
    cmd->add_option("--ert", o->ert, "early ray termination opacity (1 = off)")
        ->capture_default_str();
    cmd->add_option(
        "--gpu-budget", o->gpuBudget,
        "stream the .brk volume under this GPU memory budget in MiB (pool, page tables, skip maps, "
        "frame buffers); 0: every brick resident");
    cmd->add_option("--upload-budget", o->uploadBudget, "MiB uploaded per frame while streaming")
        ->capture_default_str();
    cmd->add_option("--host-budget", o->hostBudget,
                    "MiB of decoded bricks cached on the host while streaming")
        ->capture_default_str();
    cmd->add_option("--supersample", o->supersample,
                    "N x N rays per pixel, box-filtered (an accurate reference: one ray per pixel "
                    "is itself aliased)")
        ->capture_default_str();
    cmd->add_option("--max-frames", o->maxFrames,
                    "streaming: stop after this many frames if none is final")
        ->capture_default_str();
    cmd->add_flag("--reference", o->reference, "render with the CPU reference renderer");
    cmd->add_option("--composite", o->composite,
                    "under mpirun -np N: exact (each DVR part continues the rays of the parts in "
                    "front: the one-process image bit for bit, parts render one after another) or "
                    "parallel (parts render at once and are composited: within float rounding)")
        ->capture_default_str();
    return [o] { return run(*o); };
}

}  // namespace brickray::tools
