#include <brickray/residency/residency_manager.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <list>
#include <mutex>
#include <thread>
#include <unordered_map>

#include <br_shared.h>
#include <brickray/core/error.h>

#include "level_table.h"

namespace brickray {

namespace {
enum : uint8_t { kMissing = 0, kQueued = 1, kResident = 2, kBad = 3 };
}  // namespace

/// A finished read.
struct ResidencyManager::LoadResult {
    uint32_t id;
    Brick brick;
    std::string error;  ///< empty on success
};

/// Reads bricks on worker threads: ids in, decoded bricks (or the error) out.
struct ResidencyManager::Loader {
    using Result = LoadResult;
    Loader(const ResidencyManager& owner, int threads) : owner_(owner) {
        for (int t = 0; t < std::max(threads, 1); ++t) workers_.emplace_back([this] { work(); });
    }
    ~Loader() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& t : workers_) t.join();
    }
    void push(uint32_t id) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            queue_.push_back(id);
            ++pending_;
        }
        wake_.notify_one();
    }
    /// Everything finished so far; with `wait`, first waits until nothing is pending.
    std::vector<Result> take(bool wait) {
        std::unique_lock<std::mutex> lock(mutex_);
        if (wait) done_.wait(lock, [this] { return pending_ == 0; });
        std::vector<Result> out(std::make_move_iterator(results_.begin()),
                                std::make_move_iterator(results_.end()));
        results_.clear();
        return out;
    }
    size_t pending() {
        std::lock_guard<std::mutex> lock(mutex_);
        return pending_;
    }

  private:
    void work() {
        for (;;) {
            uint32_t id;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
                if (stop_) return;
                id = queue_.front();
                queue_.pop_front();
            }
            Result r{id, {}, {}};
            try {
                auto [level, index] = owner_.locate(id);
                r.brick = owner_.reader_->read(level, index);
                if (r.brick.kind != BrickKind::Data) r.error = "the reader returned no payload";
            } catch (const std::exception& e) {
                r.error = e.what();
            }
            {
                std::lock_guard<std::mutex> lock(mutex_);
                results_.push_back(std::move(r));
                --pending_;
            }
            done_.notify_all();
        }
    }

    const ResidencyManager& owner_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    std::deque<uint32_t> queue_;
    std::vector<Result> results_;
    size_t pending_ = 0;
    bool stop_ = false;
    std::vector<std::thread> workers_;
};

/// Decoded bricks kept on the host, least recently used dropped first.
struct ResidencyManager::HostCache {
    explicit HostCache(uint64_t budget) : budget_(budget) {}
    const Brick* find(uint32_t id) {
        auto it = index_.find(id);
        if (it == index_.end()) return nullptr;
        order_.splice(order_.begin(), order_, it->second);
        return &it->second->second;
    }
    void insert(uint32_t id, const Brick& brick) {
        uint64_t size = brick.payload.size();
        if (size > budget_ || index_.count(id)) return;
        while (bytes_ + size > budget_) {
            bytes_ -= order_.back().second.payload.size();
            index_.erase(order_.back().first);
            order_.pop_back();
        }
        order_.emplace_front(id, brick);
        index_[id] = order_.begin();
        bytes_ += size;
    }

  private:
    uint64_t budget_, bytes_ = 0;
    std::list<std::pair<uint32_t, Brick>> order_;
    std::unordered_map<uint32_t, std::list<std::pair<uint32_t, Brick>>::iterator> index_;
};

ResidencyManager::ResidencyManager(const BrkFile& file, std::shared_ptr<const BrickReader> reader,
                                   const ResidencyOptions& options)
    : file_(file), reader_(std::move(reader)), options_(options) {
    volume_ = detail::stackedVolume(file);
    GpuBrickedVolume& v = volume_;
    size_t ids = detail::brickIdCount(file);

    // Fixed parts first; the pool gets what is left.
    int requests = std::max(options.requestCapacity, 1);
    uint64_t fixed = v.pageTable->bytes() + v.constants.bytes() + options.otherGpuBytes +
                     (2 + uint64_t(requests)) * 4 + std::max<uint64_t>(ids, 1) * 4;
    int edge = v.layout.storedEdge();
    uint64_t perSlot =
        BrickPool::slotBytes(edge, v.desc.type) + 8;  // texels + used stamp + used list entry
    uint64_t slotsFit = options.gpuBudget > fixed ? (options.gpuBudget - fixed) / perSlot : 0;
    // One texture holds the pool: never more slots than the texture limit allows.
    uint64_t slotBytes = BrickPool::slotBytes(edge, v.desc.type);
    uint64_t slotsWanted = slotsFit;
    slotsFit = std::min<uint64_t>(slotsFit, gl::maxTextureBytes() / slotBytes);
    bool limited = slotsFit < slotsWanted;

    // The coarsest levels stay resident: from the coarsest, while they take at most a quarter
    // of the slots (the coarsest one always, if it fits at all); level 0 always streams.
    // Planned again whenever the pool shrinks.
    int levelCount = file.levelCount();
    uint64_t pinnedBricks = 0;
    auto planPinned = [&](uint64_t slots) {
        pinnedBricks = 0;
        pinnedLevels_ = 0;
        for (int k = levelCount - 1; k >= 0; --k) {
            uint64_t data = file.metadata().levels[size_t(k)].dataBricks;
            if (k < levelCount - 1 && ((pinnedBricks + data) * 4 > slots || k == 0)) break;
            pinnedBricks += data;
            ++pinnedLevels_;
        }
    };
    glm::ivec3 arrangement = BrickPool::arrangeAtMost(size_t(slotsFit), edge);
    uint64_t slotCount =
        uint64_t(arrangement.x) * uint64_t(arrangement.y) * uint64_t(arrangement.z);
    planPinned(slotCount);
    if (slotCount < pinnedBricks + 1) {
        uint64_t need = fixed + (pinnedBricks + 1) * perSlot;
        char text[64];
        std::snprintf(text, sizeof text, "%.2f MiB", double(options.gpuBudget) / double(1 << 20));
        throw InputError(
            file.path() + ": a GPU budget of " + text +
            " cannot hold the page tables, skip maps, frame buffers and the coarsest level (" +
            std::to_string(pinnedBricks) + " bricks); it needs at least " +
            std::to_string((need + (1 << 20) - 1) >> 20) + " MiB");
    }
    // A driver may refuse (or silently drop) a texture it reports no limit for: llvmpipe does
    // near 2 GiB. Each refusal gives a pool of 3/4 the slots, until it takes or the pinned
    // levels no longer fit.
    for (;;) {
        try {
            v.pool =
                std::make_unique<BrickPool>(arrangement, edge, v.desc.type, options.linearFilter);
            break;
        } catch (const GlError& e) {
            limited = true;
            slotCount = slotCount * 3 / 4;
            arrangement = BrickPool::arrangeAtMost(size_t(slotCount), edge);
            slotCount = uint64_t(arrangement.x) * uint64_t(arrangement.y) * uint64_t(arrangement.z);
            planPinned(slotCount);
            if (slotCount < pinnedBricks + 1)
                throw GlError(file.path() +
                              ": no brick pool the GPU accepts holds the coarsest "
                              "level (" +
                              e.what() + ")");
        }
    }
    uint64_t slotsUsed = uint64_t(v.pool->capacity());
    if (limited) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "the GPU budget leaves room for %llu brick slots (%.0f MiB); one texture "
                      "holds %llu of them (%.0f MiB), so the pool uses that",
                      static_cast<unsigned long long>(slotsWanted),
                      double(slotsWanted * slotBytes) / double(1 << 20),
                      static_cast<unsigned long long>(slotsUsed),
                      double(slotsUsed * slotBytes) / double(1 << 20));
        poolNote_ = text;
    }
    v.feedback = std::make_unique<GpuFeedback>(requests, ids, v.pool->capacity());
    v.feedback->lodBias = options.lodBias;
    v.feedback->frame = 0;
    slots_.resize(size_t(v.pool->capacity()));
    for (int s = v.pool->capacity() - 1; s >= 0; --s) freeSlots_.push_back(s);
    slotOf_.assign(ids, -1);
    state_.assign(ids, kMissing);
    if (options.hostBudget > 0) cache_ = std::make_unique<HostCache>(options.hostBudget);
    loader_ = std::make_unique<Loader>(*this, options.loaderThreads);

    // Load the pinned levels now, so that every frame has something to draw.
    for (int k = levelCount - pinnedLevels_; k < levelCount; ++k)
        for (size_t i = 0; i < file.layout(k).brickCount(); ++i)
            if (BrickKind(file.record(k, i).kind) == BrickKind::Data) {
                uint32_t id = v.levels[size_t(k)].firstId + uint32_t(i);
                state_[id] = kQueued;
                loader_->push(id);
            }
    for (LoadResult& r : loader_->take(true)) {
        auto [level, index] = locate(r.id);
        totals_.bytesRead += file.record(level, index).storedSize;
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
    v.pageTable->sync();
    tableDirty_ = false;
    totals_.gpuPeakBytes = accountedBytes();
}

ResidencyManager::~ResidencyManager() = default;

std::pair<int, size_t> ResidencyManager::locate(uint32_t id) const {
    return locateBrick(volume_.levels, id);
}

uint64_t ResidencyManager::accountedBytes() const {
    return volume_.gpuBytes() + options_.otherGpuBytes;
}

void ResidencyManager::beginFrame() {
    ++volume_.feedback->frame;
    volume_.feedback->resetCounters();
}

int ResidencyManager::takeSlot(uint64_t frame) {
    if (!freeSlots_.empty()) {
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
        state_[old] = kMissing;
        --volume_.residentBricks;
        ++totals_.evictions;
        tableDirty_ = true;
    }
    victim.brick = -1;
    return best;
}

void ResidencyManager::upload(uint32_t id, const Brick& brick, int slot) {
    volume_.pool->upload(slot, brick.payload.data());
    auto [level, index] = locate(id);
    volume_.pageTable->set(detail::pageCoord(volume_.levels[size_t(level)], index),
                           PageTable::residentEntry(volume_.pool->slotCoord(slot)));
    slots_[size_t(slot)].brick = id;
    slots_[size_t(slot)].lastUsed = volume_.feedback->frame;
    slotOf_[id] = slot;
    state_[id] = kResident;
    ++volume_.residentBricks;
    ++totals_.bricksLoaded;
    totals_.bytesUploaded += brick.payload.size();
    tableDirty_ = true;
}

void ResidencyManager::markBad(uint32_t id, const std::string& error) {
    auto [level, index] = locate(id);
    volume_.pageTable->set(detail::pageCoord(volume_.levels[size_t(level)], index),
                           PageTable::missingEntry(id, true));
    state_[id] = kBad;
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
    for (LoadResult& r : ready) {
        if (!r.error.empty()) {
            markBad(r.id, r.error);
            continue;
        }
        if (cache_) cache_->insert(r.id, r.brick);
        int slot = uploaded + slotBytes <= options_.uploadBudget ? takeSlot(frame) : -1;
        if (slot < 0) {
            state_[r.id] = kMissing;  // asked for again when a later frame still wants it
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

ResidencyReport ResidencyManager::endFrame(bool waitForLoads) {
    GpuFeedback& fb = *volume_.feedback;
    uint64_t frame = fb.frame;
    ResidencyReport report;
    report.frame = frame;
    uint64_t readBefore = totals_.bytesRead, uploadedBefore = totals_.bytesUploaded;
    ++totals_.frames;

    uint32_t counts[2];
    fb.lists.download(0, sizeof counts, counts);
    uint32_t nRequests = std::min<uint32_t>(counts[0], uint32_t(fb.requestCapacity));
    uint32_t nUsed = std::min<uint32_t>(counts[1], uint32_t(fb.usedCapacity));
    std::vector<uint32_t> lists(size_t(fb.requestCapacity) + size_t(nUsed));
    if (!lists.empty())
        fb.lists.download(2 * sizeof(uint32_t), lists.size() * sizeof(uint32_t), lists.data());
    report.requests = counts[0];
    report.usedSlots = counts[1];
    for (uint32_t k = 0; k < nUsed; ++k)
        slots_[lists[size_t(fb.requestCapacity) + k]].lastUsed = frame;

    // Requests, coarser levels first (they refine the most pixels per byte).
    std::vector<uint32_t> wanted;
    for (uint32_t k = 0; k < nRequests; ++k) {
        uint32_t payload = lists[k];
        if (shared::br_missingIsBad(payload)) {
            ++report.requestsBad;
            continue;
        }
        uint32_t id = shared::br_missingId(payload);
        if (state_[id] == kMissing) wanted.push_back(id);
    }
    std::stable_sort(wanted.begin(), wanted.end(),
                     [&](uint32_t a, uint32_t b) { return locate(a).first > locate(b).first; });

    // The view's working set does not fit when what it drew from unpinned slots plus what it
    // still wants exceeds the unpinned slots: then every later frame asks for one level
    // coarser, before reading bricks of a level that could never be resident together. The
    // shift only grows for a view (resetLevelShift), so residency cannot oscillate.
    uint64_t usedUnpinned = 0;
    for (uint32_t k = 0; k < nUsed; ++k)
        usedUnpinned += !slots_[lists[size_t(fb.requestCapacity) + k]].pinned;
    uint64_t loadable = report.requests - report.requestsBad;
    bool tooLarge = loadable > 0 && loadable + usedUnpinned > uint64_t(capacity() - pinned_);
    if (tooLarge && fb.levelShift + 1 < int(volume_.levels.size())) {
        ++fb.levelShift;
        wanted.clear();
    }

    // Slots a load may take: free ones, and those the frame did not use.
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
        state_[id] = kQueued;
        --canQueue;
    }

    uploadArrived(std::move(ready), waitForLoads);

    report.bytesRead = totals_.bytesRead - readBefore;
    report.bytesUploaded = totals_.bytesUploaded - uploadedBefore;
    report.loadsPending = loader_->pending();
    report.bricksResident = uint64_t(volume_.residentBricks);
    report.levelShift = fb.levelShift;
    bool complete = report.requests == report.requestsBad;
    report.final = complete && fb.levelShift == 0;
    report.converged = complete;
    totals_.gpuPeakBytes = std::max(totals_.gpuPeakBytes, accountedBytes());
    return report;
}

}  // namespace brickray
