#include <brickray/raycast/gpu_raycaster.h>

#include <chrono>
#include <cmath>

#include <br_shared.h>

namespace brickray {

using shared::BrRenderParams;

/// Everything a frame binds besides the program.
struct GpuRaycaster::Frame {
    BrRenderParams params;
    gl::Buffer table;
    int width, height;
};

namespace {

/// The transfer-function table with opacity corrected for the step: 1 - (1 - a)^step.
/// The reference renderer applies the same correction to the same table entries.
std::vector<glm::vec4> correctedTable(const RenderSettings& s) {
    std::vector<glm::vec4> table = s.transferFunction.sampleTable();
    for (glm::vec4& e : table) e.a = float(1.0 - std::pow(1.0 - double(e.a), s.stepVoxels));
    return table;
}

int interpolationMode(Interpolation i) {
    switch (i) {
        case Interpolation::Linear:
            return shared::BR_INTERP_LINEAR;
        case Interpolation::Nearest:
            return shared::BR_INTERP_NEAREST;
        case Interpolation::LinearExact:
            return shared::BR_INTERP_LINEAR_EXACT;
    }
    return shared::BR_INTERP_LINEAR;
}

BrRenderParams baseParams(const VolumeDesc& desc, const Camera& camera, const RenderSettings& s) {
    validate(s);
    CameraBasis basis = cameraBasis(camera);
    BrRenderParams p{};
    double aspect = double(s.width) / double(s.height);
    p.camForward = glm::vec4(glm::vec3(basis.forward), float(basis.tanHalfFov));
    p.camRight = glm::vec4(glm::vec3(basis.right), float(aspect));
    p.camUp = glm::vec4(glm::vec3(basis.up), 0.0f);
    double minSpacing = std::min(desc.spacing.x, std::min(desc.spacing.y, desc.spacing.z));
    p.eyeBox = glm::vec4(glm::vec3((camera.eye - desc.origin) / desc.spacing),
                         float(s.stepVoxels * minSpacing));
    p.invSpacing = glm::vec4(glm::vec3(1.0 / desc.spacing), float(s.stepVoxels));
    p.boxDims = glm::vec4(glm::vec3(desc.dims), float(s.earlyTermination));
    glm::dvec2 range = transferRange(s.transferFunction, desc);
    double scale = normalisedScale(desc.type) / (range.y - range.x);
    p.tfMap = glm::vec4(float(scale), float(-range.x / (range.y - range.x)),
                        float(TransferFunction::kTableSize), 0.f);
    p.imageSize = glm::ivec4(s.width, s.height, interpolationMode(s.interpolation), 0);
    p.volumeDims = glm::ivec4(desc.dims, 0);
    return p;
}

}  // namespace

GpuRaycaster::GpuRaycaster(const ShaderLibrary& shaders)
    : bricked_(shaders.compute("raycast.comp", {{"BR_DENSE", "0"}})),
      dense_(shaders.compute("raycast.comp", {{"BR_DENSE", "1"}})),
      params_(sizeof(BrRenderParams)),
      stats_(sizeof(uint32_t) * shared::BR_STAT_COUNT * shared::BR_STAT_LANES) {}

Image GpuRaycaster::render(const GpuBrickedVolume& volume, const Camera& camera,
                           const RenderSettings& settings, RenderStats* stats) {
    Frame frame{baseParams(volume.desc, camera, settings), gl::Buffer(), settings.width,
                settings.height};
    std::vector<glm::vec4> table = correctedTable(settings);
    frame.table = gl::Buffer(table.size() * sizeof(glm::vec4), table.data());
    const BrickLayout& layout = volume.layout;
    frame.params.brick = glm::ivec4(layout.brickSize, layout.apron, layout.storedEdge(), 0);
    frame.params.gridDims = glm::ivec4(layout.gridDims(), 0);
    frame.params.atlasInvSize = glm::vec4(1.0f / glm::vec3(volume.pool->atlas().size()), 0.0f);
    volume.pool->atlas().bindSampler(shared::BR_UNIT_ATLAS);
    volume.pageTable->texture().bindSampler(shared::BR_UNIT_PAGE_TABLE);
    volume.constants.bindSampler(shared::BR_UNIT_CONSTANTS);
    return run(bricked_, frame, stats);
}

Image GpuRaycaster::render(const GpuDenseVolume& volume, const Camera& camera,
                           const RenderSettings& settings, RenderStats* stats) {
    Frame frame{baseParams(volume.desc, camera, settings), gl::Buffer(), settings.width,
                settings.height};
    std::vector<glm::vec4> table = correctedTable(settings);
    frame.table = gl::Buffer(table.size() * sizeof(glm::vec4), table.data());
    volume.texture.bindSampler(shared::BR_UNIT_ATLAS);
    return run(dense_, frame, stats);
}

Image GpuRaycaster::run(const gl::ComputeProgram& program, const Frame& frame, RenderStats* stats) {
    params_.upload(0, sizeof(BrRenderParams), &frame.params);
    params_.bindUniform(shared::BR_BIND_PARAMS);
    frame.table.bindStorage(shared::BR_BIND_TF);
    stats_.clear();
    stats_.bindStorage(shared::BR_BIND_STATS);
    gl::Texture output({frame.width, frame.height, 0}, gl::Format::RGBA32F, false);
    output.bindImage(shared::BR_IMAGE_OUTPUT, true);

    auto start = std::chrono::steady_clock::now();
    unsigned group = unsigned(shared::BR_RAYCAST_GROUP);
    program.dispatch({(unsigned(frame.width) + group - 1) / group,
                      (unsigned(frame.height) + group - 1) / group, 1});
    Image image(frame.width, frame.height);
    output.download(image.pixels.data(), image.pixels.size() * sizeof(glm::vec4));
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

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
        stats->rays = uint64_t(frame.width) * uint64_t(frame.height);
        stats->raysHit = total(shared::BR_STAT_RAYS_HIT);
        stats->samples = total(shared::BR_STAT_SAMPLES);
        stats->bricksEntered = total(shared::BR_STAT_BRICKS_ENTERED);
    }
    return image;
}

}  // namespace brickray
