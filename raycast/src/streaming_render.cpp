#include <brickray/raycast/streaming_render.h>

#include <algorithm>
#include <chrono>
#include <limits>

#include <br_shared.h>
#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/residency/pool_plan.h>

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
        if (f == 0) out.firstFrameMs = out.stats.frameMs;
        out.final = out.report.final;
        if (onFrame && !onFrame(out.image, out.report)) break;
        if (out.report.final || out.report.converged) break;
    }
    return out;
}

StreamingVolume openStreaming(const BrkFile& file, const std::shared_ptr<const BrickReader>& reader,
                              const RenderSettings& settings, ResidencyOptions options) {
    const int stored = file.metadata().regionSize;
    if (settings.regionSize < stored)
        throw InputError(file.path() + ": regions of " + std::to_string(settings.regionSize) +
                         " voxels are finer than the file's (" + std::to_string(stored) + ")");
    // The region size from the grids' dims alone (at 8192 wide the finest maps take GBs):
    // nothing is built until it is chosen.
    const glm::ivec3 dims = file.desc(0).dims, bricks = file.layout(0).gridDims();
    auto mapsBytes = [&](int region) {
        return GpuSkipMaps::bytesFor((dims + region - 1) / region, bricks, settings.method);
    };
    // Doubled while the maps take over 1/8 of the budget, past the brick size too (a brick is
    // then occupied iff its region is), until one region spans the volume's longest axis.
    auto regionsPerAxis = [&](int region) {
        glm::ivec3 n = (dims + region - 1) / region;
        return std::max({n.x, n.y, n.z});
    };
    int region = settings.regionSize;
    while (mapsBytes(region) * 8 > options.gpuBudget && regionsPerAxis(region) > 1) region *= 2;
    // The coarse levels' maps at the finest size (from the file's) that keeps every map within
    // the eighth and the coarse ones within a quarter of level 0's bytes (their build time is
    // opening time, and at 8192 wide maps as large as level 0's doubled it for 4% fewer
    // samples): never at the cost of level 0's (a ray leaps as far as the further of the two
    // allows).
    int coarse = 0;
    size_t bytes = mapsBytes(region);
    if (readsLevelMaps(settings.method) && !settings.transferFunction2D && file.levelCount() > 1) {
        const int maxTexture = gl::max3DTextureSize();
        const glm::ivec3 level1 = file.desc(1).dims;
        for (int c = stored;; c *= 2) {
            size_t all = levelSkipMapsBytes(file, region, c, settings.method);
            if (all * 8 <= options.gpuBudget && (all - bytes) * 4 <= bytes &&
                levelSkipMapsFit(file, region, c, settings.method, maxTexture)) {
                coarse = c, bytes = all;
                break;
            }
            glm::ivec3 n = (level1 + c - 1) / c;
            if (std::max({n.x, n.y, n.z}) <= 1) break;
        }
    }
    options.otherGpuBytes += bytes + GpuRaycaster::frameBytes(settings);
    // The budget's floor, before the maps and the page table are built: a budget too small is
    // refused at once, with the message the manager would give.
    planPool(file, options, residencyTableBytes(file), PoolLimits::current());

    using Clock = std::chrono::steady_clock;
    auto msSince = [](Clock::time_point t) {
        return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
    };
    auto start = Clock::now();
    StreamingVolume out;
    out.regionSize = region;
    out.coarseRegionSize = coarse;
    out.maps = coarse > 0
                   ? levelSkipMaps(file, region, coarse)
                   : std::make_unique<GpuSkipMaps>(ShaderLibrary(), file.regionGrid(0, region),
                                                   bricks, file.layout(0).brickSize);
    // Built now for the settings' method (voxel classification needs the resident volume, so
    // its map is built by the first frame).
    RenderSettings s = settings;
    s.regionSize = region;
    if (settings.method != SkipMethod::VoxelClassified) {
        out.maps->ensure(GpuRaycaster::skipRequest(file.desc(0), s));
        BR_CHECK_EQ(out.maps->bytes(), bytes);
    }
    gl::finish();
    out.mapsMs = msSince(start);
    start = Clock::now();
    out.residency = std::make_unique<ResidencyManager>(file, reader, options);
    gl::finish();
    out.residencyMs = msSince(start);
    return out;
}

std::string streamedStatsJson(const StreamedFrame& f, const ResidencyManager& residency,
                              const StreamingVolume* open, double fileMs) {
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
            ", \"pool_slots\": " + std::to_string(residency.capacity()) +
            ", \"first_frame_ms\": " + std::to_string(f.firstFrameMs);
    if (open)
        json += ", \"open_file_ms\": " + std::to_string(fileMs) +
                ", \"open_maps_ms\": " + std::to_string(open->mapsMs) +
                ", \"open_residency_ms\": " + std::to_string(open->residencyMs);
    return json + "}";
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

std::vector<glm::ivec3> levelRegionDims(const BrkFile& file, int regionSize, int coarseRegionSize) {
    std::vector<glm::ivec3> dims;
    for (int k = 0; k < file.levelCount(); ++k) {
        int size = k == 0 || coarseRegionSize == 0 ? regionSize : coarseRegionSize;
        dims.push_back((file.desc(k).dims + size - 1) / size);
    }
    return dims;
}

std::vector<glm::ivec3> levelBrickGrids(const BrkFile& file) {
    std::vector<glm::ivec3> grids;
    for (int k = 0; k < file.levelCount(); ++k) grids.push_back(file.layout(k).gridDims());
    return grids;
}

std::unique_ptr<GpuSkipMaps> levelSkipMaps(const BrkFile& file, int regionSize,
                                           int coarseRegionSize) {
    std::vector<RegionGrid> grids;
    for (int k = 0; k < file.levelCount(); ++k)
        grids.push_back(
            file.regionGrid(k, k == 0 || coarseRegionSize == 0 ? regionSize : coarseRegionSize));
    return std::make_unique<GpuSkipMaps>(ShaderLibrary(), grids, levelBrickGrids(file),
                                         file.layout(0).brickSize);
}

size_t levelSkipMapsBytes(const BrkFile& file, int regionSize, int coarseRegionSize,
                          SkipMethod method) {
    return GpuSkipMaps::bytesFor(levelRegionDims(file, regionSize, coarseRegionSize),
                                 levelBrickGrids(file), method);
}

bool levelSkipMapsFit(const BrkFile& file, int regionSize, int coarseRegionSize, SkipMethod method,
                      int maxTexture) {
    std::vector<glm::ivec3> dims = levelRegionDims(file, regionSize, coarseRegionSize);
    if (dims.size() < 2) return true;
    return LevelMapLayout::of({dims.begin() + 1, dims.end()}).fits(method, maxTexture);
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
            for (int x = 0; x < grid.dims.x; ++x)
                mergeRange(out.minMax[out.index(glm::ivec3(x, y, z) / f)],
                           grid.minMax[grid.index({x, y, z})]);
    return out;
}

}  // namespace brickray
