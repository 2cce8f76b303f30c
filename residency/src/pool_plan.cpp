#include <brickray/residency/pool_plan.h>

#include <algorithm>
#include <cstdio>

#include <brickray/core/error.h>
#include <brickray/core/gl.h>
#include <brickray/residency/brick_pool.h>
#include <brickray/residency/page_table.h>
#include <brickray/residency/residency_manager.h>

#include "level_table.h"

namespace brickray {

namespace {
/// Bytes of feedback each slot costs: its used stamp and its entry of the used list.
constexpr uint64_t kFeedbackPerSlot = 8;

/// The coarsest levels stay resident: from the coarsest, while they take at most a quarter of
/// the slots (the coarsest one always, if it fits at all); level 0 always streams.
void planPinned(const BrkFile& file, PoolPlan& plan) {
    plan.pinnedBricks = 0;
    plan.pinnedLevels = 0;
    int levelCount = file.levelCount();
    for (int k = levelCount - 1; k >= 0; --k) {
        uint64_t data = file.metadata().levels[size_t(k)].dataBricks;
        if (k < levelCount - 1 && ((plan.pinnedBricks + data) * 4 > plan.slots() || k == 0)) break;
        plan.pinnedBricks += data;
        ++plan.pinnedLevels;
    }
}

bool holdsPinned(const PoolPlan& plan) {
    return plan.slots() >= plan.pinnedBricks + 1;
}
}  // namespace

uint64_t residencyTableBytes(const BrkFile& file) {
    // The entries the residency manager starts from; residency changes only Data bricks' entries,
    // which lie in stored blocks already, so the page table keeps this size.
    detail::ConstantValues constants;
    PageDirectory entries = detail::initialEntries(file, detail::planLevels(file), constants);
    return PageTable::bytesFor(entries) +
           detail::constantsBytes(constants.values.size(), file.desc(0).type);
}

PoolLimits PoolLimits::current() {
    return {gl::maxTextureBytes(), gl::max3DTextureSize()};
}

std::string PoolPlan::note() const {
    if (!limited) return {};
    char text[256];
    std::snprintf(text, sizeof text,
                  "the GPU budget leaves room for %llu brick slots (%.0f MiB); one texture holds "
                  "%llu of them (%.0f MiB), so the pool uses that",
                  static_cast<unsigned long long>(slotsWanted),
                  double(slotsWanted * slotBytes) / double(1 << 20),
                  static_cast<unsigned long long>(slots()),
                  double(slots() * slotBytes) / double(1 << 20));
    return text;
}

PoolPlan planPool(const BrkFile& file, const ResidencyOptions& options, uint64_t tableBytes,
                  const PoolLimits& limits) {
    PoolPlan plan;
    uint64_t ids =
        detail::brickIdCount(detail::planLevels(file));  // request stamps: per Data brick
    plan.requestCapacity = std::max(options.requestCapacity, 1);
    plan.fixedBytes = tableBytes + options.otherGpuBytes +
                      (2 + uint64_t(plan.requestCapacity)) * 4 + std::max<uint64_t>(ids, 1) * 4;
    int edge = file.layout(0).storedEdge();
    plan.slotBytes = BrickPool::slotBytes(edge, file.desc(0).type);
    uint64_t perSlot = plan.slotBytes + kFeedbackPerSlot;
    plan.slotsWanted =
        options.gpuBudget > plan.fixedBytes ? (options.gpuBudget - plan.fixedBytes) / perSlot : 0;
    // One texture holds the pool: never more slots than the texture limit allows.
    uint64_t slotsFit =
        std::min<uint64_t>(plan.slotsWanted, limits.maxTextureBytes / plan.slotBytes);
    plan.limited = slotsFit < plan.slotsWanted;
    plan.arrangement = BrickPool::arrangeAtMost(size_t(slotsFit), edge, limits.max3DTextureSize);
    planPinned(file, plan);
    if (!holdsPinned(plan)) {
        uint64_t need = plan.fixedBytes + (plan.pinnedBricks + 1) * perSlot;
        char text[64];
        std::snprintf(text, sizeof text, "%.2f MiB", double(options.gpuBudget) / double(1 << 20));
        throw InputError(
            file.path() + ": a GPU budget of " + text +
            " cannot hold the page tables, skip maps, frame buffers and the coarsest level (" +
            std::to_string(plan.pinnedBricks) + " bricks); it needs at least " +
            std::to_string((need + (1 << 20) - 1) >> 20) + " MiB");
    }
    return plan;
}

PoolPlan shrinkPool(const BrkFile& file, PoolPlan plan, const PoolLimits& limits,
                    const std::string& why) {
    plan.limited = true;
    plan.arrangement = BrickPool::arrangeAtMost(
        size_t(plan.slots() * 3 / 4), file.layout(0).storedEdge(), limits.max3DTextureSize);
    planPinned(file, plan);
    if (!holdsPinned(plan))
        throw GlError(file.path() + ": no brick pool the GPU accepts holds the coarsest level (" +
                      why + ")");
    return plan;
}

}  // namespace brickray
