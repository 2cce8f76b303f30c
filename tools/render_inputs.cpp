// Moved out of render_command.cpp, so that `view` reads its inputs and registers their options as
// `render` does (and `bench` writes its CSV as `render` writes its stats).
#include "render_inputs.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/atomic_file.h>
#include <brickray/core/error.h>

#include <CLI/CLI.hpp>

namespace brickray::tools {

bool isBrkFile(const std::string& path) {
    return std::filesystem::path(path).extension() == ".brk";
}

void addRenderInputOptions(CLI::App& cmd, RenderInputOptions& o) {
    cmd.add_option("--tf", o.tf,
                   "transfer function: preset.json, ramp:LO:HI, band:LO:HI, points:x,a;..., "
                   "default|bone|vessels; optional @LO,HI data range")
        ->capture_default_str();
    cmd.add_option("--step", o.step, "sample spacing in voxels")->capture_default_str();
    cmd.add_option("--channel", o.channel,
                   "volumes of several channels (MetaImage, 4D NRRD, Imaris, OME-Zarr; "
                   "BigDataViewer setups), not .brk: the one to draw");
    cmd.add_option("--dataset", o.dataset,
                   "HDF5 files: the 3D dataset to draw, by path (default: an Imaris file's image, "
                   "or the file's only 3D dataset)");
    cmd.add_option("--level", o.level,
                   "Imaris, BigDataViewer, OME-Zarr: the resolution level to read, 0 the finest")
        ->capture_default_str();
    cmd.add_option("--series", o.series,
                   "DICOM folders of several series: the one to draw (its SeriesInstanceUID, as "
                   "`brickray info FOLDER` lists them)");
    cmd.add_option("--method", o.method,
                   "empty-space skipping: none, bricks, occupancy, chebyshev, chebyshev-aniso, "
                   "voxel-classified")
        ->capture_default_str();
    cmd.add_option("--mode", o.mode, "dvr, iso or mip")->capture_default_str();
    cmd.add_option("--iso", o.iso, "isosurface value in data units (--mode iso)")
        ->capture_default_str();
    cmd.add_option("--region", o.region, "skip-map region edge in voxels: 4, 8, 16 or 32")
        ->capture_default_str();
    cmd.add_option("--brick-size", o.brickSize,
                   "brick interior edge in voxels, for volumes that are not .brk")
        ->capture_default_str();
    cmd.add_option("--lod-bias", o.lodBias,
                   "level-of-detail bias in levels, as OpenGL's texture LOD bias: 0 draws voxels "
                   "as large as a pixel, +1 one level coarser (half the detail, an eighth of the "
                   "data), -1 one finer")
        ->capture_default_str();
    cmd.add_flag("--shade", o.shade,
                 "DVR: light every visible sample with the headlight (Blinn-Phong, the normal "
                 "from the gradient, as the isosurface is lit)");
    cmd.add_flag("--jitter", o.jitter,
                 "start each ray a fraction of a step later, from a hash of its pixel: the rings "
                 "of a regular sample lattice become fine noise, identical in every run (the same "
                 "for every frame of a sequence)");
    cmd.add_flag("--preintegrated", o.preintegrated,
                 "DVR: classify each segment between two samples by the transfer function "
                 "integrated over the values it runs through (a 1024 x 1024 table built on the "
                 "GPU), so that a narrow band between samples is not missed; not with --tf2d; "
                 "iso and mip ignore it");
    cmd.add_option("--adaptive-step", o.adaptiveStep,
                   "DVR: where a skip-map region's values have so little opacity that 2, 4, 8 "
                   "or 16 steps of it hold at most E, sample it that much more sparsely (opacity "
                   "corrected); each long step changes a pixel by at most 2E. 0: off; not with "
                   "--preintegrated or --tf2d")
        ->capture_default_str();
}

void applyRenderInputs(const RenderInputOptions& o, RenderSettings& settings) {
    settings.stepVoxels = o.step;
    settings.transferFunction = TransferFunction::parse(o.tf);
    settings.method = parseSkipMethod(o.method);
    settings.mode = parseRenderMode(o.mode);
    settings.isoValue = o.iso;
    // Coarser regions are openStreaming's choice against a budget, not the user's.
    if (o.region != 4 && o.region != 8 && o.region != 16 && o.region != 32)
        throw InputError("--region " + std::to_string(o.region) + ": expected 4, 8, 16 or 32");
    settings.regionSize = o.region;
    settings.jitter = o.jitter;
    settings.shade = o.shade;
    settings.preintegrated = o.preintegrated;
    settings.adaptiveStep = o.adaptiveStep;
}

double lodFactor(double levels) {
    if (!std::isfinite(levels) || std::abs(levels) > 16)
        throw InputError("--lod-bias " + std::to_string(levels) +
                         ": expected a number of levels in [-16, 16]");
    return std::exp2(levels);
}

glm::ivec2 parseSize(const std::string& s) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 1 || h < 1)
        throw InputError("--size '" + s + "': expected WxH, e.g. 512x512");
    return {w, h};
}

Camera parseCamera(const std::string& camera, const std::string& orbit, const VolumeDesc& volume) {
    if (!camera.empty()) return Camera::parse(camera, volume);
    if (!orbit.empty()) return Camera::parseOrbit(orbit, volume);
    return Camera::orbit(volume, 30.0, 20.0, 2.5);
}

glm::vec3 parseColor(const std::string& s) {
    float r, g, b;
    char extra = 0;
    if (std::sscanf(s.c_str(), "%f,%f,%f%c", &r, &g, &b, &extra) != 3)
        throw InputError("--background '" + s + "': expected R,G,B in [0,1]");
    return {r, g, b};
}

LoadedVolume loadVolume(const std::string& spec, int brickSize, int regionSize,
                        const ReaderOptions& reader) {
    LoadedVolume v;
    if (isBrkFile(spec)) {
        // All bricks of level 0 resident (the residency manager streams them under a budget).
        BrkFile file(spec);
        v.desc = file.desc(0);
        v.bricked = file.readBrickedVolume(0);
        v.regions = file.metadata().regionSize == regionSize
                        ? file.regionGrid(0, regionSize)
                        : computeRegionMinMax(v.bricked, regionSize);
        return v;
    }
    DenseVolume dense = readWholeVolume(spec, reader);
    v.desc = dense.desc();
    v.bricked = brickVolume(dense, brickSize, 1);
    v.regions = computeRegionMinMax(v.bricked, regionSize);
    return v;
}

LoadedVolume loadVolumeForRegion(const std::string& spec, int brickSize, int regionSize,
                                 const ReaderOptions& reader) {
    LoadedVolume v = loadVolume(spec, brickSize, regionSize, reader);
    if (v.bricked.layout.brickSize % regionSize != 0)
        throw InputError(spec + ": --region " + std::to_string(regionSize) +
                         " must divide the file's brick size " +
                         std::to_string(v.bricked.layout.brickSize));
    return v;
}

void writeTextFile(const std::string& path, const std::string& text) {
    writeFileAtomically(path, text + "\n");
}

}  // namespace brickray::tools
