// brickray brick INPUT OUTPUT.brk: bricks a volume slab by slab (any reader, or gen:NAME[:SIZE])
// into a .brk file with levels of detail. Options map one to one onto BrickingOptions and, for raw
// input, ReaderOptions.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <tbb/global_control.h>

#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "commands.h"
#include "progress.h"

namespace brickray::tools {
namespace {

struct BrickCommandOptions {
    std::string input, output;
    std::string codec = "zstd", lodFilter = "auto";
    std::string dims, spacing, type, endian = "little", format;
    size_t headerBytes = 0;
    int threads = 0;
    std::string channel;  ///< "", a number, or "all"
    std::string dataset;  ///< ReaderOptions::dataset
    int level = 0;        ///< ReaderOptions::level
    std::string series;   ///< ReaderOptions::series
    uint64_t memoryMiB = 0;
    bool quiet = false;
    BrickingOptions bricking;
};

/// "X,Y,Z" as three numbers; throws InputError naming the option.
template <typename Vec>
Vec parseTriple(const std::string& text, const char* option) {
    double a, b, c;
    char extra = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &a, &b, &c, &extra) != 3)
        throw InputError(std::string(option) + " '" + text + "': expected X,Y,Z");
    return Vec(a, b, c);
}

ReaderOptions readerOptions(const BrickCommandOptions& o) {
    ReaderOptions r;
    r.format = o.format;
    if (!o.dims.empty()) {
        glm::dvec3 d = parseTriple<glm::dvec3>(o.dims, "--dims");
        r.dims = glm::ivec3(d);
        if (glm::dvec3(r.dims) != d)
            throw InputError("--dims '" + o.dims + "': expected whole numbers");
    }
    if (!o.spacing.empty()) r.spacing = parseTriple<glm::dvec3>(o.spacing, "--spacing");
    r.type = o.type;
    r.endian = o.endian;
    r.headerBytes = o.headerBytes;
    r.dataset = o.dataset;
    r.level = o.level;
    r.series = o.series;
    if (!o.channel.empty() && o.channel != "all") {
        char extra = 0;
        if (std::sscanf(o.channel.c_str(), "%d%c", &r.channel, &extra) != 1 || r.channel < 0)
            throw InputError("--channel '" + o.channel + "': expected a channel number or all");
    }
    return r;
}

/// OUTPUT with "_cN" before its extension: the file of channel N under --channel all.
std::string channelOutput(const std::string& output, int channel) {
    std::filesystem::path p(output);
    return (p.parent_path() /
            (p.stem().string() + "_c" + std::to_string(channel) + p.extension().string()))
        .string();
}

int brickOne(BrickCommandOptions& o, const ReaderOptions& reader, const std::string& output);

int run(BrickCommandOptions& o) {
    std::unique_ptr<tbb::global_control> threads;
    if (o.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(o.threads));
    o.bricking.codec = brk::parseCodec(o.codec);
    if (o.memoryMiB > (uint64_t(1) << 40)) throw InputError("--memory: at most 2^40 MiB");
    o.bricking.memoryLimit = o.memoryMiB << 20;
    if (o.lodFilter != "auto") o.bricking.lodFilter = brk::parseLodFilter(o.lodFilter);
    ReaderOptions reader = readerOptions(o);
    if (o.channel != "all") return brickOne(o, reader, o.output);
    // Every channel, each into its own file, one after the other (each file whole or absent).
    reader.channel = 0;
    const int channels = openVolumeSource(o.input, reader)->channels();
    for (int c = 0; c < channels; ++c) {
        reader.channel = c;
        brickOne(o, reader, channels == 1 ? o.output : channelOutput(o.output, c));
    }
    return 0;
}

int brickOne(BrickCommandOptions& o, const ReaderOptions& reader, const std::string& output) {
    std::unique_ptr<VolumeSource> source = openVolumeSource(o.input, reader);
    ProgressBar bar("bricking", !o.quiet);
    o.bricking.progress = [&bar](uint64_t done, uint64_t total) { bar.update(done, total); };
    auto start = std::chrono::steady_clock::now();
    BrickingResult result = brickVolumeToFile(*source, output, o.bricking);
    bar.finish();
    double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!o.quiet)
        std::printf("%s: %d levels, %s from %s of voxels in %.2f s (%.0f MB/s)%s\n", output.c_str(),
                    result.levels, formatBytes(result.fileBytes).c_str(),
                    formatBytes(result.sourceBytes).c_str(), seconds,
                    double(result.sourceBytes) / seconds / 1e6,
                    result.bandPasses > 0
                        ? (", in " + std::to_string(result.bandPasses) +
                           " passes over bands of rows to stay under the memory limit")
                              .c_str()
                        : "");
    return 0;
}

}  // namespace

Command addBrickCommand(CLI::App& app) {
    auto o = std::make_shared<BrickCommandOptions>();
    CLI::App* cmd =
        app.add_subcommand("brick", "Cut a volume into a .brk file with levels of detail");
    cmd->add_option("INPUT", o->input,
                    "volume file (raw, NRRD, NIfTI, MHD, TIFF, VDB, HDF5, BigDataViewer XML, "
                    "DICOM), a Zarr or OME-Zarr store or a DICOM series (a folder), or "
                    "gen:NAME[:SIZE]")
        ->required();
    cmd->add_option("OUTPUT", o->output, "the .brk file to write")->required();
    BrickingOptions& b = o->bricking;
    cmd->add_option("--brick-size", b.brickSize, "brick interior edge B in voxels")
        ->capture_default_str();
    cmd->add_option("--apron", b.apron, "apron A in voxels on each side (>= 1)")
        ->capture_default_str();
    cmd->add_option("--region", b.regionSize, "region edge R for min/max (power of two dividing B)")
        ->capture_default_str();
    cmd->add_option("--codec", o->codec, "payload codec: none, lz4 or zstd")->capture_default_str();
    cmd->add_option("--zstd-level", b.codecLevel, "zstd compression level (1..19)")
        ->capture_default_str();
    cmd->add_option("--lod-filter", o->lodFilter,
                    "level k+1 from level k: max (keeps thin bright features), mean (keeps "
                    "averages and a level set's zero crossing), or auto: mean for level sets, "
                    "max otherwise")
        ->capture_default_str();
    cmd->add_flag("--level-set", b.levelSet,
                  "the volume is a signed distance field (OpenVDB level sets are found by "
                  "their grid class): coarse levels keep its zero crossing");
    cmd->add_flag("--slab-path", b.slabPath,
                  "sparse sources too through dense z-planes (the reference path: the same "
                  "bytes, memory that follows the box)");
    cmd->add_option("--levels", b.maxLevels, "at most this many levels (0: down to one brick)")
        ->capture_default_str();
    cmd->add_option("--align", b.payloadAlignment, "payload alignment in bytes (power of two)")
        ->capture_default_str();
    cmd->add_option("--threads", o->threads, "worker threads (0: all cores)")
        ->capture_default_str();
    cmd->add_option("--memory", o->memoryMiB,
                    "MiB of resident memory the process may reach on a dense volume (0: a "
                    "quarter of RAM); planes too wide for it are bricked in bands of rows, level "
                    "by level, through a temporary file beside OUTPUT")
        ->capture_default_str();
    cmd->add_flag("--force", b.overwrite, "replace an existing OUTPUT");
    cmd->add_flag("--quiet", o->quiet, "no progress bar and no summary");
    cmd->add_flag(
        "--no-sync", [o](int64_t) { o->bricking.syncToDisk = false; },
        "skip fsync before the rename (faster; a crash soon after may lose the file)");
    cmd->add_option("--format", o->format,
                    "input format: raw, nrrd, nifti, mhd, tiff, vdb, hdf5 (.h5, .hdf5, Imaris "
                    ".ims, a BigDataViewer .h5), bdv (a BigDataViewer .xml), zarr (a Zarr v2/v3 "
                    "or OME-Zarr 0.4/0.5 folder), dicom (a folder of a DICOM series, or one file: "
                    "classic or enhanced multi-frame; JPEG, JPEG-LS, JPEG 2000 and RLE through "
                    "GDCM), gen (default: by content)");
    cmd->add_option("--dims", o->dims, "raw: X,Y,Z voxels");
    cmd->add_option("--type", o->type, "raw: u8, u16, i16 or f32");
    cmd->add_option("--endian", o->endian, "raw: little or big")->capture_default_str();
    cmd->add_option("--spacing", o->spacing, "raw: X,Y,Z voxel spacing");
    cmd->add_option("--header-bytes", o->headerBytes, "raw: bytes to skip at the start");
    cmd->add_option("--channel", o->channel,
                    "volumes of several channels (MetaImage, 4D NRRD, Imaris, OME-Zarr; "
                    "BigDataViewer setups): the one to brick, from 0, or all: each into OUTPUT "
                    "with _cN before its extension");
    cmd->add_option("--dataset", o->dataset,
                    "hdf5: the 3D dataset to brick, by path (/group/name; default: an Imaris "
                    "file's image, or the file's only 3D dataset)");
    cmd->add_option("--level", o->level,
                    "Imaris, BigDataViewer, OME-Zarr: the input's resolution level to read, 0 the "
                    "finest (not --levels, the levels of detail written)")
        ->capture_default_str();
    cmd->add_option("--series", o->series,
                    "dicom: the series to brick when the folder holds several (its "
                    "SeriesInstanceUID, as `brickray info FOLDER` lists them)");
    return [o] { return run(*o); };
}

}  // namespace brickray::tools
