// brickray info FILE.brk [--json]: what a .brk file holds, per level (bricks by kind, stored
// bytes and compression against the raw voxels) and the value histogram. Counts come from the
// brick tables themselves, not from the metadata's summary, so info also shows what is there.
// brickray info FOLDER lists the series of a DICOM folder (or file) instead, for brick --series.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/streaming_render.h>

#include "commands.h"
#include "progress.h"
#include "render_inputs.h"

namespace brickray::tools {
namespace {

struct InfoOptions {
    std::string path;
    bool json = false;
    // --working-set: the view whose bricks are counted.
    bool workingSet = false;
    std::string camera, orbit, size = "512x512", tf = "default", method = "chebyshev", mode = "dvr";
    double step = 0.5, iso = 128.0, lodBias = 0.0;
    int region = 8;
};

struct LevelCounts {
    uint64_t bricks = 0, data = 0, constant = 0, empty = 0, storedBytes = 0, rawBytes = 0;
};

LevelCounts countLevel(const BrkFile& file, int level) {
    LevelCounts c;
    const BrickLayout& layout = file.layout(level);
    c.bricks = layout.brickCount();
    c.rawBytes = uint64_t(file.desc(level).voxelCount()) * voxelTypeSize(file.metadata().desc.type);
    for (size_t i = 0; i < c.bricks; ++i) {
        const brk::BrickRecord& r = file.record(level, i);
        c.data += r.kind == uint8_t(BrickKind::Data);
        c.constant += r.kind == uint8_t(BrickKind::Constant);
        c.empty += r.kind == uint8_t(BrickKind::Empty);
        c.storedBytes += r.storedSize;
    }
    return c;
}

std::string dimsText(glm::ivec3 d) {
    return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

double ratio(const LevelCounts& c) {
    return c.storedBytes > 0 ? double(c.rawBytes) / double(c.storedBytes) : 0.0;
}

/// 16 rows of 16 bins each, bar length on a log scale so that sparse volumes' rare values show.
void printHistogram(const BrkHistogram& h) {
    uint64_t total = 0, peak = 0;
    std::vector<uint64_t> rows(16, 0);
    for (size_t i = 0; i < h.counts.size(); ++i)
        rows[i * 16 / h.counts.size()] += h.counts[i], total += h.counts[i];
    for (uint64_t r : rows) peak = std::max(peak, r);
    std::printf("histogram of level 0 (%llu voxels, log scale):\n",
                static_cast<unsigned long long>(total));
    double width = (h.max - h.min) / 16.0;
    for (size_t r = 0; r < rows.size(); ++r) {
        int length = rows[r] > 0 && peak > 1
                         ? 1 + int(39.0 * std::log(double(rows[r])) / std::log(double(peak)))
                         : (rows[r] > 0);
        std::printf("  %10.4g .. %-10.4g %-40s %llu\n", h.min + double(r) * width,
                    h.min + double(r + 1) * width, std::string(size_t(length), '#').c_str(),
                    static_cast<unsigned long long>(rows[r]));
    }
}

void printText(const BrkFile& file) {
    const BrkMetadata& m = file.metadata();
    const VolumeDesc& d = m.desc;
    std::printf("%s (%s, written by %s)\n", file.path().c_str(),
                formatBytes(file.header().fileSize).c_str(), m.writer.c_str());
    std::printf("  source   %s\n", d.source.c_str());
    std::printf("  volume   %s %s, spacing %g,%g,%g, origin %g,%g,%g\n", dimsText(d.dims).c_str(),
                std::string(voxelTypeName(d.type)).c_str(), d.spacing.x, d.spacing.y, d.spacing.z,
                d.origin.x, d.origin.y, d.origin.z);
    if (!d.axisAligned()) {
        const glm::dmat3& r = d.direction;
        std::printf("  axes     x (%g,%g,%g), y (%g,%g,%g), z (%g,%g,%g) in world\n", r[0].x,
                    r[0].y, r[0].z, r[1].x, r[1].y, r[1].z, r[2].x, r[2].y, r[2].z);
    }
    std::printf("  values   [%g, %g]\n", d.valueMin, d.valueMax);
    std::printf("  bricks   B=%d apron=%d region=%d, codec %s", m.brickSize, m.apron, m.regionSize,
                std::string(brk::codecName(m.codec)).c_str());
    if (m.codec == brk::Codec::Zstd) std::printf(" (level %d)", m.codecLevel);
    std::printf(", lod filter %s%s%s", std::string(brk::lodFilterName(m.lodFilter)).c_str(),
                m.levelSet ? ", level set" : "", m.sparse ? ", sparse" : "");
    if (m.sparse) std::printf(" (background %g)", m.background);
    std::printf("\n");
    std::printf(
        "  level  dims            bricks      data  constant     empty      stored   ratio\n");
    for (int k = 0; k < file.levelCount(); ++k) {
        LevelCounts c = countLevel(file, k);
        std::printf(
            "  %-5d  %-14s %7llu %9llu %9llu %9llu %11s %6.2fx\n", k,
            dimsText(file.layout(k).volumeDims).c_str(), static_cast<unsigned long long>(c.bricks),
            static_cast<unsigned long long>(c.data), static_cast<unsigned long long>(c.constant),
            static_cast<unsigned long long>(c.empty), formatBytes(c.storedBytes).c_str(), ratio(c));
    }
    printHistogram(m.histogram);
}

void printJson(const BrkFile& file) {
    const brk::FileHeader& h = file.header();
    nlohmann::json j;
    j["file"] = file.path();
    j["file_bytes"] = h.fileSize;
    j["format_version"] = h.version;
    j["index_bytes"] = h.indexSize;
    j["region_bytes"] = h.regionSize;  // the Data bricks' regions (format 3)
    const BrkMetadata& m = file.metadata();
    j["dims"] = {m.desc.dims.x, m.desc.dims.y, m.desc.dims.z};
    j["type"] = std::string(voxelTypeName(m.desc.type));
    j["spacing"] = {m.desc.spacing.x, m.desc.spacing.y, m.desc.spacing.z};
    j["origin"] = {m.desc.origin.x, m.desc.origin.y, m.desc.origin.z};
    const glm::dmat3& r = m.desc.direction;
    j["direction"] = {{r[0].x, r[0].y, r[0].z}, {r[1].x, r[1].y, r[1].z}, {r[2].x, r[2].y, r[2].z}};
    j["value_range"] = {m.desc.valueMin, m.desc.valueMax};
    j["source"] = m.desc.source;
    j["brick_size"] = m.brickSize, j["apron"] = m.apron, j["region_size"] = m.regionSize;
    j["codec"] = std::string(brk::codecName(m.codec)), j["codec_level"] = m.codecLevel;
    j["lod_filter"] = std::string(brk::lodFilterName(m.lodFilter));
    j["sparse"] = m.sparse;
    j["background"] = m.background;
    j["level_set"] = m.levelSet;
    j["histogram"] = {{"range", {m.histogram.min, m.histogram.max}},
                      {"counts", m.histogram.counts}};
    for (int k = 0; k < file.levelCount(); ++k) {
        LevelCounts c = countLevel(file, k);
        glm::ivec3 d = file.layout(k).volumeDims;
        j["levels"].push_back({{"dims", {d.x, d.y, d.z}},
                               {"bricks", c.bricks},
                               {"data_bricks", c.data},
                               {"constant_bricks", c.constant},
                               {"empty_bricks", c.empty},
                               {"stored_bytes", c.storedBytes},
                               {"raw_bytes", c.rawBytes},
                               {"compression_ratio", ratio(c)}});
    }
    std::printf("%s\n", j.dump(2).c_str());
}

/// The bricks and bytes one view needs per level, measured by the GPU ray caster's own requests.
int printWorkingSet(const BrkFile& file, const InfoOptions& o) {
    RenderSettings s;
    glm::ivec2 size = parseSize(o.size);
    s.width = size.x, s.height = size.y;
    s.stepVoxels = o.step;
    s.transferFunction = TransferFunction::parse(o.tf);
    s.method = parseSkipMethod(o.method);
    s.mode = parseRenderMode(o.mode);
    s.isoValue = o.iso;
    s.regionSize = std::max(o.region, file.metadata().regionSize);
    validate(s);
    const double lod = lodFactor(o.lodBias);
    const VolumeDesc& desc = file.desc(0);
    Camera camera = parseCamera(o.camera, o.orbit, desc);
    auto context = gl::Context::createHeadless(false);
    GpuSkipMaps maps(ShaderLibrary(), file.regionGrid(0, s.regionSize), file.layout(0).gridDims(),
                     file.layout(0).brickSize);
    GpuRaycaster raycaster;
    WorkingSet ws = measureWorkingSet(file, raycaster, &maps, camera, s, lod);
    if (o.json) {
        nlohmann::json j;
        j["file"] = file.path();
        j["image"] = {s.width, s.height};
        j["lod_bias"] = o.lodBias;
        for (const WorkingSetLevel& l : ws.levels)
            j["levels"].push_back({{"bricks", l.bricks},
                                   {"stored_bytes", l.storedBytes},
                                   {"slot_bytes", l.slotBytes}});
        j["total"] = {{"bricks", ws.total.bricks},
                      {"stored_bytes", ws.total.storedBytes},
                      {"slot_bytes", ws.total.slotBytes}};
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("%s: working set of a %dx%d view (lod bias %g, method %s)\n", file.path().c_str(),
                s.width, s.height, o.lodBias, o.method.c_str());
    std::printf("  level    bricks      stored   in the pool\n");
    for (size_t k = 0; k < ws.levels.size(); ++k)
        std::printf("  %-5zu %9llu %11s %13s\n", k,
                    static_cast<unsigned long long>(ws.levels[k].bricks),
                    formatBytes(ws.levels[k].storedBytes).c_str(),
                    formatBytes(ws.levels[k].slotBytes).c_str());
    std::printf("  total %9llu %11s %13s\n", static_cast<unsigned long long>(ws.total.bricks),
                formatBytes(ws.total.storedBytes).c_str(), formatBytes(ws.total.slotBytes).c_str());
    return 0;
}

/// The series of a DICOM folder: what `--series` takes, and whether each can be read.
int printDicomSeries(const std::string& path, bool json) {
    const std::vector<DicomSeries> all = listDicomSeries(path);
    if (json) {
        nlohmann::json j;
        j["path"] = path;
        j["series"] = nlohmann::json::array();
        for (const DicomSeries& s : all)
            j["series"].push_back({{"id", s.id},
                                   {"description", s.description},
                                   {"modality", s.modality},
                                   {"slices", s.slices},
                                   {"dims", {s.dims.x, s.dims.y, s.dims.z}},
                                   {"spacing", {s.spacing.x, s.spacing.y, s.spacing.z}},
                                   {"problem", s.problem}});
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("%s: %zu DICOM series (brick one with --series ID)\n", path.c_str(), all.size());
    for (const DicomSeries& s : all) {
        std::printf("  %s  %s '%s', %d slices, %s", s.id.c_str(),
                    s.modality.empty() ? "?" : s.modality.c_str(), s.description.c_str(), s.slices,
                    dimsText(s.dims).c_str());
        if (s.problem.empty())
            std::printf(", spacing %g,%g,%g\n", s.spacing.x, s.spacing.y, s.spacing.z);
        else
            std::printf("\n      cannot be read: %s\n", s.problem.c_str());
    }
    return 0;
}

}  // namespace

Command addInfoCommand(CLI::App& app) {
    auto o = std::make_shared<InfoOptions>();
    CLI::App* cmd = app.add_subcommand(
        "info",
        "Describe a .brk file (metadata, levels, histogram), or list a DICOM folder's series");
    cmd->add_option("FILE", o->path,
                    "the .brk file, or a DICOM folder (or file) whose series to list")
        ->required();
    cmd->add_flag("--json", o->json, "print a JSON object instead of text");
    cmd->add_flag("--working-set", o->workingSet,
                  "print the bricks and bytes one view needs at each level (a GPU frame with "
                  "nothing resident)");
    auto* camera = cmd->add_option("--camera", o->camera,
                                   "--working-set view: eye=X,Y,Z,center=X,Y,Z,up=X,Y,Z,fov=DEG");
    cmd->add_option("--orbit", o->orbit, "--working-set view: AZ,EL,DIST")->excludes(camera);
    cmd->add_option("--size", o->size, "--working-set image size WxH")->capture_default_str();
    cmd->add_option("--tf", o->tf, "--working-set transfer function (as render --tf)")
        ->capture_default_str();
    cmd->add_option("--step", o->step, "--working-set sample spacing in voxels")
        ->capture_default_str();
    cmd->add_option("--method", o->method, "--working-set skipping method")->capture_default_str();
    cmd->add_option("--mode", o->mode, "--working-set mode: dvr, iso or mip")
        ->capture_default_str();
    cmd->add_option("--iso", o->iso, "--working-set isosurface value")->capture_default_str();
    cmd->add_option("--region", o->region, "--working-set skip-map region edge")
        ->capture_default_str();
    cmd->add_option("--lod-bias", o->lodBias,
                    "--working-set level-of-detail bias in levels (as render --lod-bias)")
        ->capture_default_str();
    return [o] {
        if (!isBrkFile(o->path) && isDicomInput(o->path)) return printDicomSeries(o->path, o->json);
        BrkFile file(o->path);
        if (o->workingSet) return printWorkingSet(file, *o);
        if (o->json)
            printJson(file);
        else
            printText(file);
        return 0;
    };
}

}  // namespace brickray::tools
