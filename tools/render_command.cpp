// brickray render: builds the volume, bricks it in memory, uploads every brick and renders one
// frame with the GPU ray caster (or the CPU reference with --reference).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/readers.h>
#include <brickray/bricking/generators.h>
#include <brickray/bricking/region_minmax.h>
#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/core/image.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/reference_renderer.h>

#include "commands.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

struct RenderOptions {
    std::string volume = "gen:vessels:256";
    std::string tf = "default";
    std::string tf2d;
    std::string camera, orbit;
    std::string size = "512x512";
    double step = 0.5;
    std::string interp = "linear";
    std::string out = "brickray.png";
    std::string statsJson;
    std::string background = "0.08,0.08,0.1";
    int brickSize = 32;
    double ert = 1.0;
    bool reference = false;
    std::string method = "chebyshev";
    std::string mode = "dvr";
    double iso = 128.0;
    int region = 8;
};

void writeTextFile(const std::string& path, const std::string& text) {
    std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        if (!(out << text << "\n")) {
            std::filesystem::remove(tmp);
            throw IoError(path, "cannot write file");
        }
    }
    std::filesystem::rename(tmp, path);
}

int run(const RenderOptions& o) {
    RenderSettings settings;
    glm::ivec2 size = parseSize(o.size);
    settings.width = size.x, settings.height = size.y;
    settings.stepVoxels = o.step;
    settings.interpolation = parseInterpolation(o.interp);
    settings.transferFunction = TransferFunction::parse(o.tf);
    if (!o.tf2d.empty()) settings.transferFunction2D = TransferFunction2D::readJson(o.tf2d);
    settings.earlyTermination = o.ert;
    settings.method = parseSkipMethod(o.method);
    settings.mode = parseRenderMode(o.mode);
    settings.isoValue = o.iso;
    settings.regionSize = o.region;
    settings.countEmptySamples = !o.statsJson.empty();
    validate(settings);
    if (o.brickSize % o.region != 0)
        throw InputError("--region " + std::to_string(o.region) + " must divide --brick-size " +
                         std::to_string(o.brickSize));
    glm::vec3 background = parseColor(o.background);

    LoadedVolume volume = loadVolume(o.volume, o.brickSize, o.region, o.reference);
    if (volume.bricked.layout.brickSize % o.region != 0)
        throw InputError(o.volume + ": --region " + std::to_string(o.region) + " must divide the file's brick size " +
                         std::to_string(volume.bricked.layout.brickSize));
    Camera camera = !o.camera.empty()  ? Camera::parse(o.camera, volume.desc)
                    : !o.orbit.empty() ? Camera::parseOrbit(o.orbit, volume.desc)
                                       : Camera::orbit(volume.desc, 30.0, 20.0, 2.5);
    RenderStats stats;
    Image image;
    std::vector<float> depth;
    if (o.reference) {
        image = renderReference(volume.dense, camera, settings, {}, &stats, &depth);
    } else {
        auto context = gl::Context::createHeadless(false);
        GpuBrickedVolume gpu = uploadAll(volume.bricked, {usesHardwareFilter(settings.interpolation), 0});
        GpuSkipMaps maps(ShaderLibrary(), volume.regions, volume.bricked.layout.gridDims(),
                         volume.bricked.layout.brickSize);
        GpuRaycaster raycaster;
        image = raycaster.render(gpu, &maps, camera, settings, &stats, &depth);
    }
    // An isosurface written to EXR carries its depth (world distance from the eye) as Z.
    bool withDepth = settings.mode == RenderMode::Iso &&
                     std::filesystem::path(o.out).extension() == ".exr";
    if (withDepth) writeImageWithDepth(image, depth, o.out);
    else writeImage(image, o.out, background);
    if (!o.statsJson.empty()) writeTextFile(o.statsJson, statsJson(stats));
    std::printf("%s\n", std::filesystem::absolute(o.out).string().c_str());
    return 0;
}

}  // namespace

Command addRenderCommand(CLI::App& app) {
    auto o = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "Render one image of a volume");
    cmd->add_option("--volume", o->volume, "FILE.brk, a volume file (raw needs brick first), or gen:NAME[:SIZE] (shell, rock, vessels, sphere, ramp)")
        ->capture_default_str();
    auto* tf = cmd->add_option("--tf", o->tf,
                    "transfer function: preset.json, ramp:LO:HI, band:LO:HI, points:x,a;..., "
                    "default|bone|vessels; optional @LO,HI data range")
        ->capture_default_str();
    // Exclusive with --tf: a frame classifies with one table, and saying both is a mistake.
    cmd->add_option("--tf2d", o->tf2d,
                    "2D transfer function (value x gradient magnitude) JSON file, DVR only: "
                    "{\"widgets\":[{\"value\":[lo,hi],\"gradient\":[lo,hi],\"color\":[r,g,b],\"opacity\":a}],"
                    "\"range\":[lo,hi],\"gradientMax\":G}")
        ->excludes(tf);
    auto* camera =
        cmd->add_option("--camera", o->camera, "eye=X,Y,Z,center=X,Y,Z,up=X,Y,Z,fov=DEG");
    cmd->add_option("--orbit", o->orbit,
                    "AZ,EL,DIST: degrees, and distance in units of the largest extent")
        ->excludes(camera);
    cmd->add_option("--size", o->size, "image size WxH")->capture_default_str();
    cmd->add_option("--step", o->step, "sample spacing in voxels")->capture_default_str();
    cmd->add_option("--interp", o->interp,
                    "linear (hardware trilinear), linear-exact (shader trilinear) or nearest")
        ->capture_default_str();
    cmd->add_option("--out", o->out, "output image (.png or .exr)")->capture_default_str();
    cmd->add_option("--stats-json", o->statsJson, "write frame statistics as a JSON object");
    cmd->add_option("--background", o->background, "PNG background colour R,G,B")
        ->capture_default_str();
    cmd->add_option("--brick-size", o->brickSize, "brick interior edge in voxels")
        ->capture_default_str();
    cmd->add_option("--ert", o->ert, "early ray termination opacity (1 = off)")
        ->capture_default_str();
    cmd->add_option("--method", o->method,
                    "empty-space skipping: none, bricks, occupancy, chebyshev, chebyshev-aniso, voxel-classified")
        ->capture_default_str();
    cmd->add_option("--mode", o->mode, "dvr, iso or mip")->capture_default_str();
    cmd->add_option("--iso", o->iso, "isosurface value in data units (--mode iso)")->capture_default_str();
    cmd->add_option("--region", o->region, "skip-map region edge in voxels: 4, 8 or 16")->capture_default_str();
    cmd->add_flag("--reference", o->reference, "render with the CPU reference renderer");
    return [o] { return run(*o); };
}

}  // namespace brickray::tools
