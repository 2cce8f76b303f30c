/// @file pool_plan.h
/// How the residency manager spends its GPU budget: the fixed parts first (page table,
/// constants, feedback, what the frame needs outside the manager), then as many pool slots as
/// the rest holds, never more than one texture can hold, and the coarsest levels kept resident
/// from the start. A pure function of the file, the options and the GPU's limits, so that it
/// is tested without GL.
#pragma once

#include <cstdint>
#include <string>

#include <glm/glm.hpp>

#include <brickray/bricking/brk_file.h>

namespace brickray {

struct ResidencyOptions;

/// The GPU's limits on a pool (gl::maxTextureBytes(), gl::max3DTextureSize() in a context).
struct PoolLimits {
    uint64_t maxTextureBytes = 0;  ///< bytes one texture may hold
    int max3DTextureSize = 0;      ///< texels per axis of a 3D texture
    /// The limits of the current GL context.
    static PoolLimits current();
};

/// A budget spent: the pool's slots and the levels pinned in it.
struct PoolPlan {
    uint64_t fixedBytes = 0;    ///< page table, constants, feedback lists and stamps, other bytes
    uint64_t slotBytes = 0;     ///< texels of one slot (each also costs 8 bytes of feedback)
    uint64_t slotsWanted = 0;   ///< slots the budget leaves room for
    glm::ivec3 arrangement{0};  ///< slots per axis of the pool
    int requestCapacity = 1;    ///< entries of the request list
    int pinnedLevels = 0;       ///< levels kept resident, from the coarsest
    uint64_t pinnedBricks = 0;  ///< their Data bricks
    /// Fewer slots than the budget leaves room for: one texture holds no more, or the driver
    /// refused a larger pool.
    bool limited = false;

    uint64_t slots() const {
        return uint64_t(arrangement.x) * uint64_t(arrangement.y) * uint64_t(arrangement.z);
    }
    /// One line saying why the pool is smaller than the budget allows; empty when it is not.
    std::string note() const;
};

/// Bytes of the page table and the constant-value texture a manager of `file` creates (the
/// `tableBytes` of planPool), from the index alone: the budget can be checked before anything
/// is built.
uint64_t residencyTableBytes(const BrkFile& file);

/// Plans the pool of `file` under `options`; `tableBytes` are the bytes of the page table and
/// the constant-value texture. Throws InputError (naming the file and the budget it needs)
/// when the pool cannot hold the coarsest level.
PoolPlan planPool(const BrkFile& file, const ResidencyOptions& options, uint64_t tableBytes,
                  const PoolLimits& limits);

/// The plan with 3/4 of the slots, for a pool texture the driver refused (`why`). Throws
/// GlError when the coarsest level no longer fits.
PoolPlan shrinkPool(const BrkFile& file, PoolPlan plan, const PoolLimits& limits,
                    const std::string& why);

}  // namespace brickray
