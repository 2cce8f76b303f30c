/// @file residency_manager.h
/// Ray-guided residency under a hard GPU memory budget. The pool holds as many slots as the
/// budget leaves after everything else the frame needs (pool_plan.h), its atlas allocated as
/// bricks arrive (BrickPool::reserve); the shader
/// reports the bricks it wanted and found missing and the slots it used; after each frame the
/// manager reads both short lists, loads missing bricks on a thread pool, uploads at most the
/// upload budget, and evicts the least recently used bricks that the last frame did not use.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <brickray/bricking/brk_file.h>
#include <brickray/residency/brick_reader.h>
#include <brickray/residency/gpu_volume.h>
#include <brickray/residency/pool_plan.h>

namespace brickray {

namespace detail {
struct LoadResult;
class BrickLoader;
class HostCache;
}  // namespace detail

/// What the manager may spend.
struct ResidencyOptions {
    uint64_t gpuBudget = 256ull << 20;    ///< bytes of GPU memory, everything accounted
    uint64_t uploadBudget = 64ull << 20;  ///< bytes uploaded per frame
    uint64_t hostBudget = 0;              ///< bytes of decoded bricks cached on the host (0: none)
    /// GPU bytes the frame needs outside the manager (skip maps, frame buffers), accounted
    /// against the same budget.
    uint64_t otherGpuBytes = 0;
    int loaderThreads = 2;
    bool linearFilter = true;     ///< hardware trilinear filtering on the pool
    double lodBias = 1.0;         ///< a voxel may be this many pixel footprints large
    int requestCapacity = 16384;  ///< entries of the request list per frame
};

/// The result of one frame's feedback.
struct ResidencyReport {
    uint64_t frame = 0;
    uint64_t requests = 0;       ///< distinct missing bricks the frame wanted (bad ones included)
    uint64_t requestsBad = 0;    ///< of which known bad
    uint64_t usedSlots = 0;      ///< distinct resident bricks the frame drew from
    uint64_t bytesRead = 0;      ///< stored bytes read from the file after this frame
    uint64_t bytesUploaded = 0;  ///< bytes uploaded after this frame
    uint64_t loadsPending = 0;   ///< reads queued or in flight
    uint64_t bricksResident = 0;
    int levelShift = 0;  ///< levels added to every sample's level (working set did not fit)
    /// No missing brick was wanted at the level the view asked for: the image is complete.
    bool final = false;
    /// Nothing more will change for this view: final, or the working set cannot fit and nothing
    /// is left to load at the shifted level.
    bool converged = false;
};

/// Totals over the manager's life.
struct ResidencyTotals {
    uint64_t frames = 0, bytesRead = 0, bytesUploaded = 0, bricksLoaded = 0, evictions = 0;
    uint64_t badBricks = 0;
    uint64_t gpuPeakBytes = 0;        ///< highest accounted bytes at any frame
    std::vector<std::string> errors;  ///< one line per bad brick (brick, file, problem)
};

/// Streams the bricks of a .brk file into a budgeted GPU pool. Needs a current GL context.
class ResidencyManager {
  public:
    /// Sizes the pool from the budget and loads the pinned coarse levels (every level from the
    /// coarsest while they take at most a quarter of the slots). Throws InputError when the
    /// budget cannot hold the fixed parts and the coarsest level.
    ResidencyManager(const BrkFile& file, std::shared_ptr<const BrickReader> reader,
                     const ResidencyOptions& options);
    ~ResidencyManager();
    ResidencyManager(const ResidencyManager&) = delete;
    ResidencyManager& operator=(const ResidencyManager&) = delete;

    /// The volume to render: pass it to GpuRaycaster::render between beginFrame and endFrame.
    GpuBrickedVolume& volume() { return volume_; }
    /// Starts a frame: a new stamp, empty feedback lists.
    void beginFrame();
    /// Reads the frame's feedback, schedules loads, uploads what is ready (at most the upload
    /// budget), evicts and updates the page table. With `waitForLoads` it first waits for
    /// the reads scheduled so far (the render command), otherwise it takes what has arrived
    /// (a viewer that must stay interactive).
    ResidencyReport endFrame(bool waitForLoads);

    /// Back to the level of detail the view asks for (after the camera moved: a new view may fit).
    void resetLevelShift() { volume_.lod.levelShift = 0; }
    /// Uploads reads that have finished since the last frame (an interactive viewer calls this
    /// while it waits, then renders again when something arrived). Returns bytes uploaded.
    uint64_t uploadArrivedLoads();
    /// Reads queued or in flight.
    uint64_t loadsPending() const;
    /// GPU bytes accounted: pool, page table, constants, feedback buffers and otherGpuBytes.
    uint64_t accountedBytes() const;
    const ResidencyTotals& totals() const { return totals_; }
    int capacity() const { return volume_.pool->capacity(); }
    uint64_t budget() const { return options_.gpuBudget; }
    int pinnedSlots() const { return pinned_; }
    /// Data bricks of the levels kept resident from the start (coarsest first).
    int pinnedLevels() const { return pinnedLevels_; }
    /// One line when the pool is smaller than the budget allows because one texture could not
    /// hold more (the GPU's limit, or BRICKRAY_MAX_TEXTURE_MIB); empty otherwise.
    const std::string& poolNote() const { return poolNote_; }

  private:
    /// Where a Data brick is: not on the GPU, being read, in a slot, or known bad (never read
    /// again, drawn from a coarser level).
    enum class BrickState : uint8_t { Missing, Queued, Resident, Bad };
    struct Slot {
        int64_t brick = -1;  ///< id held, or -1
        uint64_t lastUsed = 0;
        bool pinned = false;
    };
    /// One frame's feedback lists, read back from the GPU.
    struct FrameFeedback {
        std::vector<uint32_t> requests;  ///< missing entries' payloads (id and bad flag)
        std::vector<uint32_t> used;      ///< slots drawn from
    };

    void createPool(PoolPlan plan);
    void loadPinnedLevels();
    FrameFeedback readFeedback(ResidencyReport& report);
    std::vector<uint32_t> wantedBricks(const FrameFeedback& fb, ResidencyReport& report) const;
    bool shiftIfTooLarge(const FrameFeedback& fb, const ResidencyReport& report);
    std::vector<detail::LoadResult> queueLoads(const std::vector<uint32_t>& wanted, uint64_t frame);
    void upload(uint32_t id, const Brick& brick, int slot);
    uint64_t uploadArrived(std::vector<detail::LoadResult> ready, bool waitForLoads);
    int takeSlot(uint64_t frame);
    /// Grows the pool's atlas to hold `slot` (a free one); false when the driver refused and
    /// the pool stops at what it holds.
    bool growPoolFor(int slot);
    void markBad(uint32_t id, const std::string& error);
    std::pair<int, size_t> locate(uint32_t id) const;  ///< (level, index)
    bool uploadsBefore(uint32_t a, uint32_t b) const;
    std::vector<detail::LoadResult> inUploadOrder(std::vector<detail::LoadResult> results) const;

    const BrkFile& file_;
    std::shared_ptr<const BrickReader> reader_;
    ResidencyOptions options_;
    GpuBrickedVolume volume_;
    std::vector<Slot> slots_;
    std::vector<int> freeSlots_;
    std::vector<int64_t> slotOf_;    ///< by brick id: slot, or -1
    std::vector<BrickState> state_;  ///< by brick id
    int pinned_ = 0, pinnedLevels_ = 0;
    std::unique_ptr<detail::BrickLoader> loader_;
    std::unique_ptr<detail::HostCache> cache_;
    ResidencyTotals totals_;
    bool tableDirty_ = false;
    std::string poolNote_;
};

}  // namespace brickray
