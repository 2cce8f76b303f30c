#include <brickray/raycast/streaming_render.h>

#include <algorithm>
#include <limits>

#include <br_shared.h>
#include <brickray/core/error.h>

namespace brickray {

StreamedFrame renderStreaming(ResidencyManager& residency, GpuRaycaster& raycaster,
                              GpuSkipMaps* maps, const Camera& camera,
                              const RenderSettings& settings, int maxFrames,
                              const FrameCallback& onFrame) {
    if (maxFrames < 1) throw InputError("the frame limit must be at least 1");
    StreamedFrame out;
    for (int f = 0; f < maxFrames; ++f) {
        residency.beginFrame();
        out.image =
            raycaster.render(residency.volume(), maps, camera, settings, &out.stats, &out.depth);
        out.report = residency.endFrame(true);
        out.frames = f + 1;
        out.final = out.report.final;
        if (onFrame && !onFrame(out.image, out.report)) break;
        if (out.report.final || out.report.converged) break;
    }
    return out;
}

StreamingVolume openStreaming(const BrkFile& file, const std::shared_ptr<const BrickReader>& reader,
                              const RenderSettings& settings, ResidencyOptions options) {
    const RegionGrid& stored = file.regionGrid(0);
    int brickSize = file.layout(0).brickSize;
    if (settings.regionSize < stored.regionSize)
        throw InputError(file.path() + ": regions of " + std::to_string(settings.regionSize) +
                         " voxels are finer than the file's (" + std::to_string(stored.regionSize) +
                         ")");
    StreamingVolume out;
    RenderSettings s = settings;
    for (int region = settings.regionSize;; region *= 2) {
        s.regionSize = region;
        out.maps = std::make_unique<GpuSkipMaps>(ShaderLibrary(), coarsenRegionGrid(stored, region),
                                                 file.layout(0).gridDims(), brickSize);
        // Built now for the settings' method, so that bytes() is what the frames will hold.
        if (settings.method != SkipMethod::VoxelClassified)
            out.maps->ensure(GpuRaycaster::skipRequest(file.desc(0), s));
        out.regionSize = region;
        if (out.maps->bytes() * 8 <= options.gpuBudget || region * 2 > brickSize) break;
    }
    options.otherGpuBytes += out.maps->bytes() + GpuRaycaster::frameBytes(settings);
    out.residency = std::make_unique<ResidencyManager>(file, reader, options);
    return out;
}

std::string streamedStatsJson(const StreamedFrame& f, const ResidencyManager& residency) {
    std::string json = statsJson(f.stats);
    json.pop_back();  // the closing brace
    const ResidencyTotals& t = residency.totals();
    json += ", \"frames\": " + std::to_string(f.frames) +
            ", \"final\": " + (f.final ? "true" : "false") +
            ", \"converged\": " + (f.report.converged ? "true" : "false") +
            ", \"bytes_read\": " + std::to_string(t.bytesRead) +
            ", \"bytes_uploaded\": " + std::to_string(t.bytesUploaded) +
            ", \"gpu_peak_bytes\": " + std::to_string(t.gpuPeakBytes) +
            ", \"gpu_budget_bytes\": " + std::to_string(residency.budget()) +
            ", \"bricks_resident\": " + std::to_string(f.report.bricksResident) +
            ", \"bricks_coarser\": " + std::to_string(f.report.requests) +
            ", \"level_shift\": " + std::to_string(f.report.levelShift) +
            ", \"bad_bricks\": " + std::to_string(t.badBricks) +
            ", \"pool_slots\": " + std::to_string(residency.capacity()) + "}";
    return json;
}

WorkingSet measureWorkingSet(const BrkFile& file, GpuRaycaster& raycaster, GpuSkipMaps* maps,
                             const Camera& camera, const RenderSettings& settings, double lodBias,
                             int levelShift) {
    GpuBrickedVolume none =
        uploadNoneResident(file, usesHardwareFilter(settings.interpolation), lodBias);
    none.lod.levelShift = levelShift;
    GpuFeedback& fb = *none.feedback;
    fb.resetCounters();
    raycaster.render(none, maps, camera, settings);
    uint32_t count = 0;
    fb.lists.download(0, sizeof count, &count);
    count = std::min<uint32_t>(count, uint32_t(fb.requestCapacity));
    std::vector<uint32_t> ids(count);
    if (count > 0) fb.lists.download(2 * sizeof(uint32_t), count * sizeof(uint32_t), ids.data());
    WorkingSet ws;
    ws.levels.resize(size_t(file.levelCount()));
    uint64_t slot = BrickPool::slotBytes(file.layout(0).storedEdge(), file.desc(0).type);
    for (uint32_t payload : ids) {
        auto [level, index] = locateBrick(none.levels, shared::br_missingId(payload));
        WorkingSetLevel& l = ws.levels[size_t(level)];
        ++l.bricks;
        l.storedBytes += file.record(level, index).storedSize;
        l.slotBytes += slot;
    }
    for (const WorkingSetLevel& l : ws.levels) {
        ws.total.bricks += l.bricks;
        ws.total.storedBytes += l.storedBytes;
        ws.total.slotBytes += l.slotBytes;
    }
    return ws;
}

RegionGrid coarsenRegionGrid(const RegionGrid& grid, int regionSize) {
    if (regionSize < grid.regionSize || regionSize % grid.regionSize != 0)
        throw InputError("region size " + std::to_string(regionSize) + " is not a multiple of " +
                         std::to_string(grid.regionSize));
    int f = regionSize / grid.regionSize;
    if (f == 1) return grid;
    RegionGrid out;
    out.regionSize = regionSize;
    out.dims = (grid.dims + f - 1) / f;
    float inf = std::numeric_limits<float>::infinity();
    out.minMax.assign(size_t(out.dims.x) * size_t(out.dims.y) * size_t(out.dims.z),
                      glm::vec2(inf, -inf));
    for (int z = 0; z < grid.dims.z; ++z)
        for (int y = 0; y < grid.dims.y; ++y)
            for (int x = 0; x < grid.dims.x; ++x) {
                glm::vec2 v = grid.minMax[grid.index({x, y, z})];
                glm::vec2& o = out.minMax[out.index(glm::ivec3(x, y, z) / f)];
                o = {std::min(o.x, v.x), std::max(o.y, v.y)};
            }
    return out;
}

}  // namespace brickray
