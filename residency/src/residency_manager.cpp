// The residency manager: a budgeted pool filled by what the rays ask for. The pool is planned
// once (pool_plan.cpp), the pinned coarse levels are loaded, and then each frame's feedback
// (the bricks it found missing, the slots it drew from) drives reads on the loader threads
// (brick_loader.cpp), a host cache (host_cache.cpp), uploads within a per-frame budget and
// least-recently-used eviction of slots the last frame did not use.
#include <brickray/residency/residency_manager.h>

#include <algorithm>
#include <cstdio>

#include <br_shared.h>
#include <brickray/core/error.h>

#include "brick_loader.h"
#include "host_cache.h"
#include "level_table.h"

namespace brickray {

using detail::LoadResult;

ResidencyManager::ResidencyManager(const BrkFile& file, std::shared_ptr<const BrickReader> reader,
                                   const ResidencyOptions& options)
    : file_(file), reader_(std::move(reader)), options_(options) {
    volume_ = detail::stackedVolume(file);
    volume_.lod.bias = options.lodBias;
    createPool(planPool(file, options, volume_.pageTable->bytes() + volume_.constants.bytes(),
                        PoolLimits::current()));
    size_t ids = detail::brickIdCount(volume_.levels);
    slots_.resize(size_t(capacity()));
    for (int s = capacity() - 1; s >= 0; --s) freeSlots_.push_back(s);
    slotOf_.assign(ids, -1);
    state_.assign(ids, BrickState::Missing);
    if (options.hostBudget > 0) cache_ = std::make_unique<detail::HostCache>(options.hostBudget);
    loader_ = std::make_unique<detail::BrickLoader>(
        [this](uint32_t id) {
            auto [level, index] = locate(id);
            return reader_->read(level, index);
        },
        options.loaderThreads);
    loadPinnedLevels();
    totals_.gpuPeakBytes = accountedBytes();
}

ResidencyManager::~ResidencyManager() = default;

void ResidencyManager::createPool(PoolPlan plan) {
    // A driver may refuse (or silently drop) a texture it reports no limit for: llvmpipe does
    // near 2 GiB. Each refusal gives a pool of 3/4 the slots, until it takes or the pinned
    // levels no longer fit.
    GpuBrickedVolume& v = volume_;
    for (;;) {
        try {
            // The atlas starts with the layers of slots the pinned levels fill and grows as
            // bricks arrive (takeSlot): a first frame does not wait for the whole pool to be
            // allocated, which llvmpipe zero-fills (about 1.3 s for 1 GiB here).
            int perLayer = plan.arrangement.x * plan.arrangement.y;
            int layers = std::max<int>(1, int((plan.pinnedBricks + uint64_t(perLayer) - 1) /
                                              uint64_t(std::max(perLayer, 1))));
            v.pool = std::make_unique<BrickPool>(plan.arrangement, v.layout.storedEdge(),
                                                 v.desc.type, options_.linearFilter, layers);
            break;
        } catch (const GlError& e) {
            plan = shrinkPool(file_, plan, PoolLimits::current(), e.what());
        }
    }
    pinnedLevels_ = plan.pinnedLevels;
    poolNote_ = plan.note();
    v.feedback = std::make_unique<GpuFeedback>(plan.requestCapacity, detail::brickIdCount(v.levels),
                                               v.pool->capacity());
    v.feedback->frame = 0;
}

void ResidencyManager::loadPinnedLevels() {
    // Loaded now, so that every frame has something to draw; never evicted.
    int levelCount = file_.levelCount();
    for (int k = levelCount - pinnedLevels_; k < levelCount; ++k) {
        const GpuLevel& level = volume_.levels[size_t(k)];
        for (size_t i = 0; i < level.dataBricks.size(); ++i) {
            uint32_t id = level.firstId + uint32_t(i);
            state_[id] = BrickState::Queued;
            loader_->push(id);
        }
    }
    for (LoadResult& r : inUploadOrder(loader_->take(true))) {
        auto [level, index] = locate(r.id);
        totals_.bytesRead += file_.record(level, index).storedSize;
        if (!r.error.empty()) {
            markBad(r.id, r.error);
            continue;
        }
        int slot = takeSlot(0);
        BR_CHECK_GE(slot, 0);
        upload(r.id, r.brick, slot);
        slots_[size_t(slot)].pinned = true;
        ++pinned_;
    }
    volume_.pageTable->sync();
    tableDirty_ = false;
}

std::pair<int, size_t> ResidencyManager::locate(uint32_t id) const {
    return locateBrick(volume_.levels, id);
}

bool ResidencyManager::uploadsBefore(uint32_t a, uint32_t b) const {
    // Coarser levels first: they refine the most pixels per byte. Then by id, so that neither
    // the order of the GPU's request list nor the order reads finish in decides which slot a
    // brick lands in (hardware filtering rounds by texel position: the image would differ).
    int la = locate(a).first, lb = locate(b).first;
    return la != lb ? la > lb : a < b;
}

std::vector<LoadResult> ResidencyManager::inUploadOrder(std::vector<LoadResult> results) const {
    std::sort(results.begin(), results.end(),
              [&](const LoadResult& a, const LoadResult& b) { return uploadsBefore(a.id, b.id); });
    return results;
}

uint64_t ResidencyManager::accountedBytes() const {
    return volume_.gpuBytes() + options_.otherGpuBytes;
}

void ResidencyManager::beginFrame() {
    ++volume_.feedback->frame;
    volume_.feedback->resetCounters();
}

int ResidencyManager::takeSlot(uint64_t frame) {
    if (!freeSlots_.empty() && growPoolFor(freeSlots_.back())) {
        int s = freeSlots_.back();
        freeSlots_.pop_back();
        return s;
    }
    // The least recently used slot that the frame just drawn did not use.
    int best = -1;
    for (size_t s = 0; s < slots_.size(); ++s) {
        const Slot& slot = slots_[s];
        if (slot.pinned || slot.lastUsed >= frame) continue;
        if (best < 0 || slot.lastUsed < slots_[size_t(best)].lastUsed) best = int(s);
    }
    if (best < 0) return -1;
    Slot& victim = slots_[size_t(best)];
    if (victim.brick >= 0) {
        uint32_t old = uint32_t(victim.brick);
        auto [level, index] = locate(old);
        volume_.pageTable->set(detail::pageCoord(volume_.levels[size_t(level)], index),
                               PageTable::missingEntry(old));
        slotOf_[old] = -1;
        state_[old] = BrickState::Missing;
        --volume_.residentBricks;
        ++totals_.evictions;
        tableDirty_ = true;
    }
    victim.brick = -1;
    return best;
}

bool ResidencyManager::growPoolFor(int slot) {
    // Free slots are taken in index order, so the ones past the atlas are exactly the free
    // ones: after a refusal they are dropped and eviction takes over.
    BrickPool& pool = *volume_.pool;
    if (slot < pool.allocatedSlots()) return true;
    uint64_t accounted = accountedBytes();
    uint64_t spare = options_.gpuBudget > accounted ? options_.gpuBudget - accounted : 0;
    uint64_t before = pool.bytes();
    try {
        uint64_t peak = pool.reserve(slot, spare);
        // The peak of the growth (old and new atlas together, when copied on the GPU).
        uint64_t atPeak = accounted - before + peak;
        totals_.gpuPeakBytes = std::max({totals_.gpuPeakBytes, atPeak, accountedBytes()});
        return true;
    } catch (const GlError& e) {
        pool.capAtAllocated();
        std::erase_if(freeSlots_, [&](int s) { return s >= pool.capacity(); });
        slots_.resize(size_t(pool.capacity()));
        poolNote_ = "the driver refused a larger brick pool (" + std::string(e.what()) +
                    "): holding " + std::to_string(pool.capacity()) + " slots";
        std::fprintf(stderr, "brickray: %s\n", poolNote_.c_str());
        return false;
    }
}

void ResidencyManager::upload(uint32_t id, const Brick& brick, int slot) {
    volume_.pool->upload(slot, brick.payload.data());
    auto [level, index] = locate(id);
    volume_.pageTable->set(detail::pageCoord(volume_.levels[size_t(level)], index),
                           PageTable::residentEntry(volume_.pool->slotCoord(slot)));
    slots_[size_t(slot)].brick = id;
    slots_[size_t(slot)].lastUsed = volume_.feedback->frame;
    slotOf_[id] = slot;
    state_[id] = BrickState::Resident;
    ++volume_.residentBricks;
    ++totals_.bricksLoaded;
    totals_.bytesUploaded += brick.payload.size();
    tableDirty_ = true;
}

void ResidencyManager::markBad(uint32_t id, const std::string& error) {
    auto [level, index] = locate(id);
    volume_.pageTable->set(detail::pageCoord(volume_.levels[size_t(level)], index),
                           PageTable::missingEntry(id, true));
    state_[id] = BrickState::Bad;
    ++totals_.badBricks;
    glm::ivec3 b = file_.layout(level).brickCoord(index);
    // The reader's errors usually start with the file's name already.
    std::string why =
        error.starts_with(file_.path() + ": ") ? error.substr(file_.path().size() + 2) : error;
    std::string line = file_.path() + ": level " + std::to_string(level) + " brick (" +
                       std::to_string(b.x) + "," + std::to_string(b.y) + "," + std::to_string(b.z) +
                       ") is bad, drawing a coarser level (" + why + ")";
    totals_.errors.push_back(line);
    std::fprintf(stderr, "brickray: %s\n", line.c_str());
    tableDirty_ = true;
}

uint64_t ResidencyManager::uploadArrived(std::vector<LoadResult> ready, bool waitForLoads) {
    // Upload what has arrived, within the upload budget; the rest waits for the next frame.
    // A slot is never taken from a brick the last frame drew from.
    uint64_t frame = volume_.feedback->frame;
    uint64_t slotBytes = BrickPool::slotBytes(volume_.pool->slotEdge(), volume_.desc.type);
    for (LoadResult& r : loader_->take(waitForLoads)) ready.push_back(std::move(r));
    uint64_t uploaded = 0;
    for (LoadResult& r : inUploadOrder(std::move(ready))) {
        if (!r.error.empty()) {
            markBad(r.id, r.error);
            continue;
        }
        if (cache_) cache_->insert(r.id, r.brick);
        int slot = uploaded + slotBytes <= options_.uploadBudget ? takeSlot(frame) : -1;
        if (slot < 0) {
            state_[r.id] = BrickState::Missing;  // asked for again when a later frame wants it
            continue;
        }
        upload(r.id, r.brick, slot);
        uploaded += slotBytes;
    }
    if (tableDirty_) {
        volume_.pageTable->sync();
        tableDirty_ = false;
    }
    return uploaded;
}

uint64_t ResidencyManager::uploadArrivedLoads() {
    uint64_t before = totals_.bytesUploaded;
    uploadArrived({}, false);
    return totals_.bytesUploaded - before;
}

uint64_t ResidencyManager::loadsPending() const {
    return loader_->pending();
}

ResidencyManager::FrameFeedback ResidencyManager::readFeedback(ResidencyReport& report) {
    GpuFeedback& fb = *volume_.feedback;
    uint32_t counts[2];
    fb.lists.download(0, sizeof counts, counts);
    report.requests = counts[0];
    report.usedSlots = counts[1];
    // The lists hold at most their capacity; the counters count every append.
    uint32_t nRequests = std::min<uint32_t>(counts[0], uint32_t(fb.requestCapacity));
    uint32_t nUsed = std::min<uint32_t>(counts[1], uint32_t(fb.usedCapacity));
    std::vector<uint32_t> lists(size_t(fb.requestCapacity) + size_t(nUsed));
    if (!lists.empty())
        fb.lists.download(2 * sizeof(uint32_t), lists.size() * sizeof(uint32_t), lists.data());
    FrameFeedback out;
    out.requests.assign(lists.begin(), lists.begin() + nRequests);
    out.used.assign(lists.begin() + fb.requestCapacity, lists.end());
    return out;
}

std::vector<uint32_t> ResidencyManager::wantedBricks(const FrameFeedback& fb,
                                                     ResidencyReport& report) const {
    // Missing bricks not yet queued, in upload order; bad ones are counted and never read
    // again.
    std::vector<uint32_t> wanted;
    for (uint32_t payload : fb.requests) {
        if (shared::br_missingIsBad(payload)) {
            ++report.requestsBad;
            continue;
        }
        uint32_t id = shared::br_missingId(payload);
        if (state_[id] == BrickState::Missing) wanted.push_back(id);
    }
    std::sort(wanted.begin(), wanted.end(),
              [&](uint32_t a, uint32_t b) { return uploadsBefore(a, b); });
    return wanted;
}

bool ResidencyManager::shiftIfTooLarge(const FrameFeedback& fb, const ResidencyReport& report) {
    // The view's working set does not fit when what it drew from unpinned slots plus what it
    // still wants exceeds the unpinned slots: then every later frame asks for one level
    // coarser, before reading bricks of a level that could never be resident together. The
    // shift only grows for a view (resetLevelShift), so residency cannot oscillate.
    uint64_t usedUnpinned = 0;
    for (uint32_t slot : fb.used) usedUnpinned += !slots_[slot].pinned;
    uint64_t loadable = report.requests - report.requestsBad;
    bool tooLarge = loadable > 0 && loadable + usedUnpinned > uint64_t(capacity() - pinned_);
    if (!tooLarge || volume_.lod.levelShift + 1 >= int(volume_.levels.size())) return false;
    ++volume_.lod.levelShift;
    return true;
}

std::vector<LoadResult> ResidencyManager::queueLoads(const std::vector<uint32_t>& wanted,
                                                     uint64_t frame) {
    // At most what the upload budget and the slots the frame did not use can take, less what
    // is already in flight. Cached bricks come back at once, ready to upload.
    uint64_t available = freeSlots_.size();
    for (const Slot& s : slots_)
        if (!s.pinned && s.brick >= 0 && s.lastUsed < frame) ++available;
    uint64_t slotBytes = BrickPool::slotBytes(volume_.pool->slotEdge(), volume_.desc.type);
    uint64_t perFrame =
        std::max<uint64_t>(1, options_.uploadBudget / std::max<uint64_t>(slotBytes, 1));
    uint64_t inFlight = loader_->pending();
    uint64_t canQueue = std::min(available, perFrame);
    canQueue = canQueue > inFlight ? canQueue - inFlight : 0;
    std::vector<LoadResult> ready;
    for (uint32_t id : wanted) {
        if (canQueue == 0) break;
        const Brick* cached = cache_ ? cache_->find(id) : nullptr;
        if (cached) {
            ready.push_back({id, *cached, {}});
        } else {
            loader_->push(id);
            auto [level, index] = locate(id);
            totals_.bytesRead += file_.record(level, index).storedSize;
        }
        state_[id] = BrickState::Queued;
        --canQueue;
    }
    return ready;
}

ResidencyReport ResidencyManager::endFrame(bool waitForLoads) {
    uint64_t frame = volume_.feedback->frame;
    ResidencyReport report;
    report.frame = frame;
    uint64_t readBefore = totals_.bytesRead, uploadedBefore = totals_.bytesUploaded;
    ++totals_.frames;

    FrameFeedback fb = readFeedback(report);
    for (uint32_t slot : fb.used) slots_[slot].lastUsed = frame;
    std::vector<uint32_t> wanted = wantedBricks(fb, report);
    if (shiftIfTooLarge(fb, report)) wanted.clear();
    uploadArrived(queueLoads(wanted, frame), waitForLoads);

    report.bytesRead = totals_.bytesRead - readBefore;
    report.bytesUploaded = totals_.bytesUploaded - uploadedBefore;
    report.loadsPending = loader_->pending();
    report.bricksResident = uint64_t(volume_.residentBricks);
    report.levelShift = volume_.lod.levelShift;
    bool complete = report.requests == report.requestsBad;
    report.final = complete && volume_.lod.levelShift == 0;
    report.converged = complete;
    totals_.gpuPeakBytes = std::max(totals_.gpuPeakBytes, accountedBytes());
    return report;
}

}  // namespace brickray
