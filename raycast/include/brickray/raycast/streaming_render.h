/// @file streaming_render.h
/// Frames of a view rendered while its bricks stream in: each frame is drawn from what is
/// resident, then the residency manager reads what it missed and loads it, until a frame is
/// final (nothing missing at the wanted level), nothing more can change, or a frame limit.
#pragma once

#include <functional>
#include <vector>

#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/residency/residency_manager.h>

namespace brickray {

/// The last frame of a streamed view.
struct StreamedFrame {
    Image image;
    std::vector<float> depth;
    RenderStats stats;        ///< of the last frame
    ResidencyReport report;   ///< of the last frame
    int frames = 0;           ///< frames rendered
    double firstFrameMs = 0;  ///< the first frame's dispatch to read-back (its stats.frameMs)
    bool final = false;       ///< the last frame was final
};

/// Called after every frame with its image and report; return false to stop early.
using FrameCallback = std::function<bool(const Image&, const ResidencyReport&)>;

/// Renders frames until one is final, the view has converged (the working set does not fit:
/// coarser levels drawn, nothing left to load), or `maxFrames`. Loads are waited for between
/// frames, so the number of frames does not depend on disk speed.
StreamedFrame renderStreaming(ResidencyManager& residency, GpuRaycaster& raycaster,
                              GpuSkipMaps* maps, const Camera& camera,
                              const RenderSettings& settings, int maxFrames,
                              const FrameCallback& onFrame = {});

/// A .brk file streamed under a GPU budget: its skip maps and its residency manager.
struct StreamingVolume {
    std::unique_ptr<GpuSkipMaps> maps;
    std::unique_ptr<ResidencyManager> residency;
    int regionSize = 8;  ///< of the skip maps: render with settings.regionSize set to it
    /// Of the coarse levels' maps, in their own voxels (0: level 0's maps only).
    int coarseRegionSize = 0;
    /// Wall time of opening, GPU work included (each part ends with a glFinish): the skip
    /// maps (the file's regions merged at regionSize, uploaded, built for the method) and
    /// the residency manager (page tables, pool, pinned levels read and uploaded).
    double mapsMs = 0, residencyMs = 0;
};

/// Picks the skip maps' region size for `settings` from the dims alone (doubled from
/// settings.regionSize, past the brick size if need be, until level 0's maps take at most an
/// eighth of options.gpuBudget, or one region spans the longest axis), then for the distance
/// methods the finest region size from the file's for the coarse levels' maps (levelSkipMaps) that
/// keeps every map within that eighth, the coarse maps within a quarter of level 0's bytes and
/// the stacks within the 3D-texture limit (none if no size does), checks the budget's floor, then
/// builds the maps once from the file's regions and the manager, with the maps and the frame
/// buffers of `settings` counted in options.otherGpuBytes. Throws InputError when
/// settings.regionSize is finer than the file's regions or the budget is too small (before anything
/// is built).
StreamingVolume openStreaming(const BrkFile& file, const std::shared_ptr<const BrickReader>& reader,
                              const RenderSettings& settings, ResidencyOptions options);

/// statsJson() of the last frame with the residency report: frames, final, converged,
/// bytes_read, bytes_uploaded, gpu_peak_bytes, gpu_budget_bytes, bricks_resident,
/// bricks_coarser, level_shift, bad_bricks (totals over the manager's life where it says so),
/// first_frame_ms, and where `open` is given the opening's open_file_ms (`fileMs`: the
/// BrkFile, measured by the caller), open_maps_ms and open_residency_ms.
std::string streamedStatsJson(const StreamedFrame& frame, const ResidencyManager& residency,
                              const StreamingVolume* open = nullptr, double fileMs = 0);

/// Bricks and bytes a view needs at one level of detail.
struct WorkingSetLevel {
    uint64_t bricks = 0;
    uint64_t storedBytes = 0;  ///< as stored in the file (what a load reads)
    uint64_t slotBytes = 0;    ///< decoded, with aprons (what the pool holds)
};
/// What a view needs: the Data bricks its samples want at the levels they want, with nothing
/// resident (so no ray terminates early: exact with early termination off, an upper bound with it).
struct WorkingSet {
    std::vector<WorkingSetLevel> levels;
    WorkingSetLevel total;
};
/// `levelShift`: as the manager's when a view does not fit.
WorkingSet measureWorkingSet(const BrkFile& file, GpuRaycaster& raycaster, GpuSkipMaps* maps,
                             const Camera& camera, const RenderSettings& settings, double lodBias,
                             int levelShift = 0);

/// Regions per axis of each level's skip map of `file`: level 0 at `regionSize`, every level
/// k >= 1 at `coarseRegionSize` of its own voxels (0: the same as level 0's), so that level
/// k's regions span coarseRegionSize 2^k level-0 voxels.
std::vector<glm::ivec3> levelRegionDims(const BrkFile& file, int regionSize,
                                        int coarseRegionSize = 0);
/// Bricks per axis of each level of `file`.
std::vector<glm::ivec3> levelBrickGrids(const BrkFile& file);
/// Skip maps of every level of `file` at those region sizes, from the file's regions (the
/// GpuSkipMaps constructor for levels).
std::unique_ptr<GpuSkipMaps> levelSkipMaps(const BrkFile& file, int regionSize,
                                           int coarseRegionSize = 0);
/// GpuSkipMaps::bytesFor() of levelSkipMaps(file, regionSize, coarseRegionSize) built for
/// `method`, and whether its stacks fit the 3D-texture limit `maxTexture`, from the dims alone.
size_t levelSkipMapsBytes(const BrkFile& file, int regionSize, int coarseRegionSize,
                          SkipMethod method);
bool levelSkipMapsFit(const BrkFile& file, int regionSize, int coarseRegionSize, SkipMethod method,
                      int maxTexture);

/// A region grid merged to a coarser region size (a power-of-two multiple of the grid's):
/// each region's range is the union of the ranges it covers (mergeRange), so occupancy stays
/// conservative. BrkFile::regionGrid(level, size) builds the same grid straight from a file.
RegionGrid coarsenRegionGrid(const RegionGrid& grid, int regionSize);

}  // namespace brickray
