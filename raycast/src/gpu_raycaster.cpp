#include <brickray/raycast/gpu_raycaster.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <br_shared.h>
#include <brickray/core/error.h>
#include <brickray/raycast/adaptive_step.h>

namespace brickray {

using shared::BrRenderParams;

/// Everything a frame binds besides the program.
struct GpuRaycaster::Frame {
    BrRenderParams params;
    gl::Buffer table;
    gl::Buffer table2d;  ///< BR_TF2D variants only
    int width, height;
    const gl::Buffer* preint = nullptr;  ///< BR_PREINT variants only: the pre-integrated table
    const RenderPart* part = nullptr;    ///< BR_PART variants only
    gl::Buffer adaptive{};               ///< BR_ADAPTIVE variants only: adaptivePrefix
};

namespace {

/// The transfer-function table as the frame classifies with it: DVR corrects opacity for the
/// step (1 - (1 - a)^step, as the reference renderer does); MIP and iso use it as it is.
std::vector<glm::vec4> frameTable(const RenderSettings& s) {
    std::vector<glm::vec4> table = s.transferFunction.sampleTable();
    if (s.mode == RenderMode::Dvr)
        for (glm::vec4& e : table) e.a = float(1.0 - std::pow(1.0 - double(e.a), s.stepVoxels));
    return table;
}

/// The 2D table, step-corrected as frameTable() does.
std::vector<glm::vec4> frameTable2D(const RenderSettings& s, const VolumeDesc& desc) {
    std::vector<glm::vec4> table =
        s.transferFunction2D->sampleTable(gradientMax2D(*s.transferFunction2D, desc));
    for (glm::vec4& e : table) e.a = float(1.0 - std::pow(1.0 - double(e.a), s.stepVoxels));
    return table;
}

/// Data range of the table the frame classifies with.
glm::dvec2 frameRange(const RenderSettings& s, const VolumeDesc& desc) {
    return s.transferFunction2D ? transferRange2D(*s.transferFunction2D, desc)
                                : transferRange(s.transferFunction, desc);
}

int interpolationMode(Interpolation i) {
    switch (i) {
        case Interpolation::Linear:
            return BR_INTERP_LINEAR;
        case Interpolation::Nearest:
            return BR_INTERP_NEAREST;
        case Interpolation::LinearExact:
            return BR_INTERP_LINEAR_EXACT;
    }
    return BR_INTERP_LINEAR;
}

int modeCode(RenderMode m) {
    switch (m) {
        case RenderMode::Dvr:
            return BR_MODE_DVR;
        case RenderMode::Iso:
            return BR_MODE_ISO;
        case RenderMode::Mip:
            return BR_MODE_MIP;
    }
    return BR_MODE_DVR;
}

int methodCode(SkipMethod m) {
    switch (m) {
        case SkipMethod::None:
            return BR_METHOD_NONE;
        case SkipMethod::Bricks:
            return BR_METHOD_BRICKS;
        case SkipMethod::Occupancy:
            return BR_METHOD_OCCUPANCY;
        case SkipMethod::Chebyshev:
            return BR_METHOD_CHEBYSHEV;
        case SkipMethod::ChebyshevAniso:
            return BR_METHOD_CHEBYSHEV_ANISO;
        case SkipMethod::VoxelClassified:
            return BR_METHOD_VOXEL_CLASSIFIED;
    }
    return BR_METHOD_NONE;
}

BrRenderParams baseParams(const VolumeDesc& desc, const Camera& camera, const RenderSettings& s) {
    validate(s);
    CameraBasis basis = boxCameraBasis(camera, desc);
    BrRenderParams p{};
    double aspect = double(s.width) / double(s.height);
    p.camForward = glm::vec4(glm::vec3(basis.forward), float(basis.tanHalfFov));
    p.camRight = glm::vec4(glm::vec3(basis.right), float(aspect));
    p.camUp = glm::vec4(glm::vec3(basis.up), 0.0f);
    double minSpacing = std::min(desc.spacing.x, std::min(desc.spacing.y, desc.spacing.z));
    p.eyeBox = glm::vec4(glm::vec3(desc.toBox(camera.eye)), float(s.stepVoxels * minSpacing));
    p.invSpacing = glm::vec4(glm::vec3(1.0 / desc.spacing), float(s.stepVoxels));
    p.boxDims = glm::vec4(glm::vec3(desc.dims), float(s.earlyTermination));
    glm::dvec2 range = frameRange(s, desc);
    double typeScale = normalisedScale(desc.type);
    // The 2D gradient coordinate: normalised units per voxel to data units, over gradientMax.
    double gradientCoord =
        s.transferFunction2D ? typeScale / gradientMax2D(*s.transferFunction2D, desc) : 0.0;
    p.tfMap =
        glm::vec4(float(typeScale / (range.y - range.x)), float(-range.x / (range.y - range.x)),
                  float(TransferFunction::kTableSize), float(gradientCoord));
    p.imageSize = glm::ivec4(s.width, s.height, interpolationMode(s.interpolation),
                             s.jitter ? int(s.frame % 0x7fffffffu) + 1 : 0);
    p.volumeDims = glm::ivec4(desc.dims, 0);
    p.skip = glm::ivec4(methodCode(s.method), modeCode(s.mode), s.regionSize,
                        (s.countEmptySamples ? shared::BR_FLAG_COUNT_EMPTY : 0) |
                            (s.shade ? shared::BR_FLAG_SHADE : 0));
    p.modeParams = glm::vec4(float(s.isoValue / typeScale), float(1.0 / typeScale),
                             float(shared::BR_GRADIENT_OFFSET), 0.0f);
    glm::dvec3 light = shared::br_headlight(basis.forward, basis.up, basis.right);
    p.light = glm::vec4(glm::vec3(light), float(shared::BR_SHADE_EXPONENT));
    if (s.part) {
        // Infinite bounds stay infinite in float; finite ones are brick boundaries, exact.
        const int rowEnd = s.part->rowEnd > 0 ? s.part->rowEnd : s.height;
        if (s.part->rowBegin < 0 || s.part->rowBegin >= rowEnd || rowEnd > s.height)
            throw InputError("a part's band of rows must lie inside the image");
        p.partLo = glm::vec4(glm::vec3(s.part->lo), float(s.part->rowBegin));
        p.partHi = glm::vec4(glm::vec3(s.part->hi), float(rowEnd));
        if (s.part->resume) p.skip.w |= shared::BR_FLAG_RESUME;
    }
    return p;
}

}  // namespace

double GpuRaycaster::attachPreintegration(Frame& frame, const RenderSettings& s) {
    if (!usesPreintegration(s)) return 0.0;
    if (!preint_) preint_ = std::make_unique<GpuPreintegration>(shaders_);
    double ms = preint_->ensure(s.transferFunction.sampleTable(), s.stepVoxels);
    frame.preint = &preint_->table();
    return ms;
}

void GpuRaycaster::attachTable2D(Frame& frame, const VolumeDesc& desc, const RenderSettings& s) {
    if (!s.transferFunction2D) return;
    std::vector<glm::vec4> table = frameTable2D(s, desc);
    frame.table2d = gl::Buffer(table.size() * sizeof(glm::vec4), table.data());
}

SkipMapRequest GpuRaycaster::skipRequest(const VolumeDesc& desc, const RenderSettings& s) {
    SkipMapRequest r;
    r.method = s.method;
    r.iso = s.mode == RenderMode::Iso;
    r.isoValue = float(s.isoValue);
    r.table = s.transferFunction2D ? frameTable2D(s, desc) : frameTable(s);
    // Pre-integration's extinction is zero exactly where the unscaled opacity is (a step
    // correction may round a tiny opacity to 0 that the extinction keeps).
    if (usesPreintegration(s)) r.table = s.transferFunction.sampleTable();
    glm::dvec2 range = frameRange(s, desc);
    r.scale = float(1.0 / (range.y - range.x));
    r.offset = float(-range.x / (range.y - range.x));
    r.tf2d = s.transferFunction2D.has_value();
    // Tetrahedron offsets h (modeParams.z): |g| <= sqrt(3) (max - min) / (2h).
    if (r.tf2d)
        r.gradientBoundScale = float(std::sqrt(3.0) / (2.0 * shared::BR_GRADIENT_OFFSET) /
                                     gradientMax2D(*s.transferFunction2D, desc));
    return r;
}

std::map<std::string, std::string> GpuRaycaster::variantDefines(bool dense, const RenderSettings& s,
                                                                bool lod) {
    return {{"BR_DENSE", dense ? "1" : "0"},
            {"BR_LOD", !dense && lod ? "1" : "0"},
            {"BR_INTERP", std::to_string(interpolationMode(s.interpolation))},
            {"BR_MODE", std::to_string(modeCode(s.mode))},
            {"BR_METHOD", std::to_string(dense ? BR_METHOD_NONE : methodCode(s.method))},
            {"BR_COUNT_EMPTY", !dense && s.countEmptySamples ? "1" : "0"},
            {"BR_TF2D", s.transferFunction2D && s.mode == RenderMode::Dvr ? "1" : "0"},
            {"BR_PREINT", usesPreintegration(s) ? "1" : "0"},
            {"BR_PART", !dense && s.part ? "1" : "0"},
            {"BR_ADAPTIVE", !dense && usesAdaptiveStep(s) ? "1" : "0"},
            {"BR_PROFILE", !dense && s.profile ? "1" : "0"}};
}

size_t GpuRaycaster::frameBytes(const RenderSettings& s) {
    size_t pixels = size_t(s.width) * size_t(s.height);
    size_t images =
        pixels * (gl::formatSize(gl::Format::RGBA32F) + gl::formatSize(gl::Format::R32F));
    size_t tables = size_t(TransferFunction::kTableSize) * sizeof(glm::vec4);
    if (s.transferFunction2D)
        tables += size_t(shared::BR_TF2D_VALUES * shared::BR_TF2D_GRADIENTS) * sizeof(glm::vec4);
    if (usesPreintegration(s)) tables += GpuPreintegration::bytes(TransferFunction::kTableSize);
    if (usesAdaptiveStep(s))
        tables += size_t(shared::BR_ADAPTIVE_SHIFTS) * (TransferFunction::kTableSize + 1) *
                  sizeof(uint32_t);
    // A part's MIP maxima, and the frame it resumes from.
    if (s.part)
        images += pixels * (2 * gl::formatSize(gl::Format::R32F) +
                            (s.part->resume ? gl::formatSize(gl::Format::RGBA32F) : 0));
    size_t fixed =
        sizeof(BrRenderParams) + sizeof(uint32_t) * shared::BR_STAT_COUNT * shared::BR_STAT_LANES;
    return images + tables + fixed;
}

const gl::ComputeProgram& GpuRaycaster::program(bool dense, const RenderSettings& settings,
                                                bool lod) {
    std::map<std::string, std::string> defines = variantDefines(dense, settings, lod);
    std::string key;
    for (const auto& [name, value] : defines) key += name + "=" + value + ";";
    auto it = programs_.find(key);
    if (it == programs_.end())
        it = programs_.emplace(key, shaders_.compute("raycast.comp", defines)).first;
    return it->second;
}

GpuRaycaster::GpuRaycaster(const ShaderLibrary& shaders)
    : shaders_(shaders),
      params_(sizeof(BrRenderParams)),
      stats_(sizeof(uint32_t) * shared::BR_STAT_COUNT * shared::BR_STAT_LANES),
      dummyMinMax_(glm::ivec3(1), gl::Format::RG32F, false),
      dummyMap_(glm::ivec3(1), gl::Format::R8UI, false) {
    program(false, RenderSettings{});
    program(true, RenderSettings{});
    glm::vec2 none(0.0f);
    dummyMinMax_.upload(glm::ivec3(0), glm::ivec3(1), &none);
    uint8_t one = 1;
    dummyMap_.upload(glm::ivec3(0), glm::ivec3(1), &one);
}

void GpuRaycaster::bindSkipTextures(const GpuSkipMaps* maps, bool levelMaps) const {
    (maps ? maps->regionMinMax() : dummyMinMax_).bindSampler(shared::BR_UNIT_MINMAX);
    (maps ? maps->occupancy() : dummyMap_).bindSampler(shared::BR_UNIT_OCCUPANCY);
    (maps && maps->brickOccupancy() ? maps->brickOccupancy() : dummyMap_)
        .bindSampler(shared::BR_UNIT_BRICK_OCC);
    (maps ? maps->distance() : dummyMap_).bindSampler(shared::BR_UNIT_DISTANCE);
    (maps && maps->octantStack() ? maps->octantStack() : dummyMap_)
        .bindSampler(shared::BR_UNIT_OCTANTS);
    (levelMaps && maps->levelDistance() ? maps->levelDistance() : dummyMap_)
        .bindSampler(shared::BR_UNIT_LEVEL_DISTANCE);
    (levelMaps && maps->levelOctants() ? maps->levelOctants() : dummyMap_)
        .bindSampler(shared::BR_UNIT_LEVEL_OCTANTS);
}

Image GpuRaycaster::render(const GpuBrickedVolume& volume, const Camera& camera,
                           const RenderSettings& settings, RenderStats* stats) {
    if (settings.method != SkipMethod::None)
        throw InputError("skipping method " + std::string(skipMethodName(settings.method)) +
                         " needs skip maps");
    return render(volume, nullptr, camera, settings, stats, nullptr);
}

Image GpuRaycaster::render(const GpuBrickedVolume& volume, GpuSkipMaps* maps, const Camera& camera,
                           const RenderSettings& requested, RenderStats* stats,
                           std::vector<float>* depth) {
    // Adaptive steps that could only lengthen steps through opacity 0 change nothing: the frame
    // is drawn without them (adaptiveStepsMatter).
    std::vector<uint32_t> adaptive;
    std::optional<RenderSettings> withoutAdaptive;
    if (usesAdaptiveStep(requested)) {
        std::vector<glm::vec4> table = frameTable(requested);
        adaptive = adaptivePrefix(table, requested.adaptiveStep);
        if (!adaptiveStepsMatter(table, adaptive)) {
            withoutAdaptive = requested;
            withoutAdaptive->adaptiveStep = 0.0;
        }
    }
    const RenderSettings& settings = withoutAdaptive ? *withoutAdaptive : requested;
    if (!maps && (settings.method != SkipMethod::None || settings.countEmptySamples))
        throw InputError("skipping and empty-sample counts need the volume's skip maps");
    if (maps && maps->regionSize() != settings.regionSize)
        throw InputError("the skip maps were built with another region size");
    if (requested.profile && !gl::hasExtension("GL_ARB_shader_clock"))
        throw InputError("--profile needs GL_ARB_shader_clock, which this driver does not have");
    if (!maps && usesAdaptiveStep(requested))
        throw InputError("--adaptive-step needs the volume's skip maps (their regions' ranges)");
    Frame frame{baseParams(volume.desc, camera, settings), gl::Buffer(), gl::Buffer(),
                settings.width, settings.height};
    std::vector<glm::vec4> table = frameTable(settings);
    frame.table = gl::Buffer(table.size() * sizeof(glm::vec4), table.data());
    attachTable2D(frame, volume.desc, settings);
    double preintMs = attachPreintegration(frame, settings);
    if (settings.part) {
        const PartFrame* resume = settings.part->resume.get();
        size_t pixels = size_t(settings.width) * size_t(settings.height);
        if (resume && (resume->image.width != settings.width ||
                       resume->image.height != settings.height || resume->depth.size() != pixels))
            throw InputError("the frame a part resumes from is not the frame's size");
        frame.part = &*settings.part;
    }
    const BrickLayout& layout = volume.layout;
    frame.params.brick = glm::ivec4(layout.brickSize, layout.apron, layout.storedEdge(), 0);
    frame.params.gridDims = glm::ivec4(layout.gridDims(), 0);
    frame.params.atlasInvSize = glm::vec4(1.0f / glm::vec3(volume.pool->atlas().size()), 0.0f);
    frame.params.regionDims = glm::ivec4(maps ? maps->regionDims() : glm::ivec3(1), 0);
    if (usesAdaptiveStep(settings)) {
        // The step-corrected table's per-shift prefix sums, and its data-to-table map.
        frame.adaptive = gl::Buffer(adaptive.size() * sizeof(uint32_t), adaptive.data());
        SkipMapRequest r = skipRequest(volume.desc, settings);
        frame.params.adaptive = glm::vec4(r.scale, r.offset, float(table.size()), 0.0f);
    }
    bool lod = volume.stacked;
    if (lod) {
        BR_CHECK(volume.feedback != nullptr && !volume.levels.empty());
        const GpuFeedback& fb = *volume.feedback;
        if (int(volume.levels.size()) > shared::BR_MAX_LEVELS)
            throw InputError("too many levels of detail");
        frame.params.residency = glm::ivec4(int(fb.frame), fb.requestCapacity, fb.usedCapacity,
                                            int(volume.levels.size()));
        glm::ivec3 slots = volume.pool->slotsPerAxis();
        frame.params.pool = glm::ivec4(slots.x, slots.y, volume.lod.levelShift, 0);
        // A pixel at distance t spans 2 t tan(fov/2) / height world units; in voxels of the
        // largest spacing, so that no level's voxel exceeds the footprint along any axis.
        double maxSpacing =
            std::max(volume.desc.spacing.x, std::max(volume.desc.spacing.y, volume.desc.spacing.z));
        double tanHalf = double(frame.params.camForward.w);
        frame.params.lodParams =
            glm::vec4(float(2.0 * tanHalf / double(settings.height) / maxSpacing),
                      float(volume.lod.bias), 0.0f, 0.0f);
        for (size_t k = 0; k < volume.levels.size(); ++k) {
            frame.params.levelGrid[k] = glm::ivec4(volume.levels[k].grid, volume.levels[k].pageZ);
            frame.params.levelDims[k] = glm::ivec4(volume.levels[k].dims, 0);
        }
        fb.lists.bindStorage(shared::BR_BIND_FEEDBACK);
        fb.requestStamps.bindStorage(shared::BR_BIND_REQUEST_STAMPS);
        fb.usedStamps.bindStorage(shared::BR_BIND_USED_STAMPS);
    }
    // Voxel classification reads the volume as this frame samples it: the same parameters,
    // table and textures, which it binds itself.
    params_.upload(0, sizeof(BrRenderParams), &frame.params);
    VolumeBindings bindings{params_, frame.table, volume.pool->atlas(), *volume.pageTable,
                            volume.constants};
    double rebuildMs = maps ? maps->ensure(skipRequest(volume.desc, settings), &bindings) : 0.0;
    // Known only once the octant maps exist (run() uploads the parameters again).
    frame.params.octantStride = glm::ivec4(maps ? maps->octantStride() : glm::ivec3(0), 0);
    // Maps of every level: a sample reads the map of the level it wants (br_skip.glsl).
    bool levelMaps = lod && maps && maps->hasLevelMaps(settings.method);
    if (levelMaps) {
        const LevelMapLayout& l = maps->levelLayout();
        if (size_t(maps->levelCount()) < volume.levels.size())
            throw InputError("the skip maps cover " + std::to_string(maps->levelCount()) +
                             " levels and the volume has " + std::to_string(volume.levels.size()));
        for (size_t k = 1; k < volume.levels.size(); ++k) {
            size_t j = k - 1;                              // the stacks start at level 1
            int edge = l.regionEdge[j], size = edge >> k;  // in level-0 and level-k voxels
            glm::ivec3 regions = (volume.levels[k].dims + size - 1) / size;
            if (l.regions[j] != regions || (size << k) != edge || l.levelOrigin[j] > 0xffff)
                throw InputError("the skip maps of level " + std::to_string(k) +
                                 " were built for another volume");
            frame.params.levelRegions[k] =
                glm::ivec4(regions, l.levelOrigin[j] | (std::countr_zero(unsigned(edge)) << 16));
        }
        frame.params.regionDims.w = l.levelAxis | (l.octantAxis << 2);
        frame.params.skip.w |= shared::BR_FLAG_LEVEL_MAPS;
    }
    bindings.bind();
    bindSkipTextures(maps, levelMaps);
    Image image = run(program(false, settings, lod), frame, stats, depth);
    if (stats) stats->skipmapMs = rebuildMs, stats->preintMs = preintMs;
    return image;
}

Image GpuRaycaster::render(const GpuDenseVolume& volume, const Camera& camera,
                           const RenderSettings& settings, RenderStats* stats,
                           std::vector<float>* depth) {
    if (settings.part) throw InputError("a part of a distributed frame needs a bricked volume");
    if (usesAdaptiveStep(settings))
        throw InputError("--adaptive-step needs a bricked volume (its skip maps' regions)");
    Frame frame{baseParams(volume.desc, camera, settings), gl::Buffer(), gl::Buffer(),
                settings.width, settings.height};
    frame.params.skip.x = BR_METHOD_NONE;
    frame.params.skip.w = 0;
    std::vector<glm::vec4> table = frameTable(settings);
    frame.table = gl::Buffer(table.size() * sizeof(glm::vec4), table.data());
    attachTable2D(frame, volume.desc, settings);
    double preintMs = attachPreintegration(frame, settings);
    volume.texture.bindSampler(shared::BR_UNIT_ATLAS);
    bindSkipTextures(nullptr);
    Image image = run(program(true, settings), frame, stats, depth);
    if (stats) stats->preintMs = preintMs;
    return image;
}

Image GpuRaycaster::run(const gl::ComputeProgram& program, const Frame& frame, RenderStats* stats,
                        std::vector<float>* depth) {
    params_.upload(0, sizeof(BrRenderParams), &frame.params);
    params_.bindUniform(shared::BR_BIND_PARAMS);
    frame.table.bindStorage(shared::BR_BIND_TF);
    if (frame.table2d.size() > 0) frame.table2d.bindStorage(shared::BR_BIND_TF2D);
    if (frame.preint) frame.preint->bindStorage(shared::BR_BIND_PREINT);
    if (frame.adaptive.size() > 0) frame.adaptive.bindStorage(shared::BR_BIND_ADAPTIVE);
    stats_.clear();
    stats_.bindStorage(shared::BR_BIND_STATS);
    gl::Texture output({frame.width, frame.height, 0}, gl::Format::RGBA32F, false);
    gl::Texture depthImage({frame.width, frame.height, 0}, gl::Format::R32F, false);
    output.bindImage(shared::BR_IMAGE_OUTPUT, true);
    depthImage.bindImage(shared::BR_IMAGE_DEPTH, true);
    // A part: its MIP maxima, and the frame it resumes from (1 x 1 stand-ins when it does not).
    std::optional<gl::Texture> partValue, resume, resumeDepth;
    if (frame.part) {
        const PartFrame* from = frame.part->resume.get();
        glm::ivec3 size = from ? glm::ivec3(frame.width, frame.height, 0) : glm::ivec3(1, 1, 0);
        partValue.emplace(glm::ivec3(frame.width, frame.height, 0), gl::Format::R32F, false);
        resume.emplace(size, gl::Format::RGBA32F, false);
        resumeDepth.emplace(size, gl::Format::R32F, false);
        if (from) {
            // Only the band's rows are read.
            const int y0 = int(frame.params.partLo.w), y1 = int(frame.params.partHi.w);
            const size_t at = size_t(y0) * size_t(frame.width);
            const glm::ivec3 rows(frame.width, y1 - y0, 1);
            resume->upload(glm::ivec3(0, y0, 0), rows, from->image.pixels.data() + at);
            resumeDepth->upload(glm::ivec3(0, y0, 0), rows, from->depth.data() + at);
        }
        partValue->bindImage(shared::BR_IMAGE_PART_VALUE, true);
        resume->bindImage(shared::BR_IMAGE_RESUME, false);
        resumeDepth->bindImage(shared::BR_IMAGE_RESUME_DEPTH, false);
    }

    auto start = std::chrono::steady_clock::now();
    unsigned group = unsigned(shared::BR_RAYCAST_GROUP);
    // A part's band of rows (partLo.w, partHi.w; the whole image otherwise).
    const int rows =
        frame.part ? int(frame.params.partHi.w) - int(frame.params.partLo.w) : frame.height;
    program.dispatch(
        {(unsigned(frame.width) + group - 1) / group, (unsigned(rows) + group - 1) / group, 1});
    Image image(frame.width, frame.height);
    // A part's band: only its rows are read back (the others stay zero).
    const int y0 = frame.part ? int(frame.params.partLo.w) : 0;
    const size_t at = size_t(y0) * size_t(frame.width), count = size_t(frame.width) * size_t(rows);
    const glm::ivec3 band(frame.width, rows, 1), bandStart(0, y0, 0);
    output.download(bandStart, band, image.pixels.data() + at, count * sizeof(glm::vec4));
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (depth) {
        depth->assign(size_t(frame.width) * size_t(frame.height),
                      std::numeric_limits<float>::infinity());
        depthImage.download(bandStart, band, depth->data() + at, count * sizeof(float));
    }
    partValues_.clear();
    if (partValue && frame.params.skip.y == BR_MODE_MIP) {
        partValues_.assign(size_t(frame.width) * size_t(frame.height),
                           -std::numeric_limits<float>::infinity());
        partValue->download(bandStart, band, partValues_.data() + at, count * sizeof(float));
    }
    if (stats) {
        std::vector<uint32_t> lanes(size_t(shared::BR_STAT_COUNT * shared::BR_STAT_LANES));
        stats_.download(0, lanes.size() * sizeof(uint32_t), lanes.data());
        auto total = [&](int counter) {
            uint64_t sum = 0;
            for (int l = 0; l < shared::BR_STAT_LANES; ++l)
                sum += lanes[size_t(counter * shared::BR_STAT_LANES + l)];
            return sum;
        };
        *stats = RenderStats{};
        stats->frameMs = ms;
        stats->rays = uint64_t(frame.width) * uint64_t(rows);
        stats->raysHit = total(shared::BR_STAT_RAYS_HIT);
        stats->samples = total(shared::BR_STAT_SAMPLES);
        stats->bricksEntered = total(shared::BR_STAT_BRICKS_ENTERED);
        stats->samplesEmpty = total(shared::BR_STAT_SAMPLES_EMPTY);
        stats->mapReads = total(shared::BR_STAT_MAP_READS);
        stats->leaps = total(shared::BR_STAT_LEAPS);
        stats->bricksCoarser = total(shared::BR_STAT_COARSER);
        for (int k = 0; k < shared::BR_STAT_PHASES; ++k)
            stats->phaseTicks[size_t(k)] = double(total(shared::BR_STAT_PHASE_SETUP + k)) *
                                           double(1 << shared::BR_PROFILE_SHIFT);
    }
    return image;
}

}  // namespace brickray
