// The streaming volume: a .brk file under the viewer's GPU budget through the residency manager.
// Each rendered frame's feedback is read right after it (afterRender), and reads that finish
// while the viewer waits are uploaded in update(), which then asks for a new frame: coarser
// levels first, finer ones as they arrive (progressive refinement).
#include <brickray/viewer/view_volume.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include <brickray/core/error.h>
#include <brickray/core/shader.h>
#include <brickray/raycast/gpu_raycaster.h>
#include <brickray/raycast/streaming_render.h>

namespace brickray::viewer {
namespace {

bool sameCamera(const Camera& a, const Camera& b) {
    return a.eye == b.eye && a.center == b.center && a.up == b.up && a.fovDegrees == b.fovDegrees;
}

class StreamingViewVolume final : public ViewVolume {
  public:
    StreamingViewVolume(const std::string& path, glm::ivec2 windowSize)
        : file_(path), desc_(file_.desc(0)), windowSize_(windowSize) {
        // Histograms from the finest level of at most 2^24 voxels: for the eye, not statistics.
        int level = 0;
        while (level + 1 < file_.levelCount() && file_.desc(level).voxelCount() > (size_t(1) << 24))
            ++level;
        histograms_ = computeHistograms(file_.readBrickedVolume(level));
    }

    const VolumeDesc& desc() const override { return desc_; }

    bool update(const Camera& camera, const ViewerSettings& settings) override {
        double bias = std::exp2(settings.lodBias);  // the panel's bias is in levels
        if (!residency_ || settings.gpuBudgetBytes != budget_ || bias != lodBias_) {
            budget_ = settings.gpuBudgetBytes;
            lodBias_ = bias;
            ResidencyOptions o;
            o.gpuBudget = budget_;
            o.lodBias = bias;
            o.linearFilter = usesHardwareFilter(settings.render.interpolation);
            // Every skip map the viewer may build, at its largest (octant maps), and the
            // full-resolution frame buffers, counted against the same budget.
            RenderSettings full = settings.render;
            full.width = windowSize_.x, full.height = windowSize_.y;
            o.otherGpuBytes = GpuRaycaster::frameBytes(full) + mapsBytesBound();
            residency_.reset();
            residency_ = std::make_unique<ResidencyManager>(
                file_, std::make_shared<BrkFileReader>(file_), o);
            if (!residency_->poolNote().empty())
                std::fprintf(stderr, "brickray: %s\n", residency_->poolNote().c_str());
            residency_->beginFrame();
            lastCamera_ = camera;
            return true;
        }
        if (!sameCamera(camera, lastCamera_)) residency_->resetLevelShift();
        lastCamera_ = camera;
        bool again = frameNeeded_;
        frameNeeded_ = false;
        return (residency_->uploadArrivedLoads() > 0) | again;
    }

    void afterRender() override {
        if (!residency_) return;
        report_ = residency_->endFrame(false);
        residency_->beginFrame();
        // The feedback moved on (a level shift) with nothing to wait for: only another frame
        // of the same view can show it and ask again.
        frameNeeded_ = !report_.final && !report_.converged && report_.loadsPending == 0;
    }

    const GpuBrickedVolume& gpu() const override { return residency_->volume(); }

    GpuSkipMaps& skipMaps(int regionSize) override {
        int stored = file_.metadata().regionSize;
        if (regionSize < stored)
            throw InputError(file_.path() + ": regions of " + std::to_string(regionSize) +
                             " voxels are finer than the file's (" + std::to_string(stored) + ")");
        // Every level's maps: coarse samples leap through their own level's regions.
        std::unique_ptr<GpuSkipMaps>& maps = maps_[regionSize];
        if (!maps) maps = levelSkipMaps(file_, regionSize);
        return *maps;
    }

    ResidencyStatus status() const override {
        ResidencyStatus s;
        if (!residency_) return s;
        s.residentBricks = size_t(residency_->volume().residentBricks);
        s.dataBricks = size_t(residency_->capacity());  // the HUD shows resident against the pool
        s.residentBytes = size_t(residency_->accountedBytes());
        s.outstandingRequests =
            size_t(report_.requests - report_.requestsBad + residency_->loadsPending());
        s.converged = report_.converged && residency_->loadsPending() == 0;
        bool coarser = report_.levelShift > 0 || report_.requests > report_.requestsBad;
        if (s.converged && coarser)
            s.coarserReason = "budget: the view's bricks do not fit " +
                              std::to_string(budget_ >> 20) + " MiB; drawn " +
                              std::to_string(report_.levelShift) + " level(s) coarser";
        else if (s.converged && report_.requestsBad > 0)
            s.coarserReason = "read errors: " + std::to_string(report_.requestsBad) +
                              " bad brick(s) drawn from a coarser level";
        return s;
    }
    const VolumeHistograms& histograms() const override { return histograms_; }

  private:
    /// Every skip map of every region size the file allows, at its largest.
    uint64_t mapsBytesBound() const {
        uint64_t total = 0;
        for (int r = file_.metadata().regionSize; r <= file_.layout(0).brickSize; r *= 2)
            total += GpuSkipMaps::maxBytes(levelRegionDims(file_, r), levelBrickGrids(file_));
        return total;
    }

    BrkFile file_;
    VolumeDesc desc_;
    glm::ivec2 windowSize_;
    std::unique_ptr<ResidencyManager> residency_;
    uint64_t budget_ = 0;
    double lodBias_ = 1.0;
    bool frameNeeded_ = false;
    Camera lastCamera_;
    ResidencyReport report_;
    std::map<int, std::unique_ptr<GpuSkipMaps>> maps_;
    VolumeHistograms histograms_;
};

}  // namespace

std::unique_ptr<ViewVolume> makeStreamingVolume(const std::string& brkPath, glm::ivec2 windowSize) {
    return std::make_unique<StreamingViewVolume>(brkPath, windowSize);
}

}  // namespace brickray::viewer
