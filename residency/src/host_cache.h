// host_cache.h (residency-internal): decoded bricks kept in host memory under a byte budget,
// least recently used dropped first, so that a brick evicted from the GPU and wanted again is
// uploaded without a second read.
#pragma once

#include <cstdint>
#include <list>
#include <unordered_map>
#include <utility>

#include <brickray/bricking/bricker.h>

namespace brickray::detail {

/// Bricks by global id, at most `budget` payload bytes.
class HostCache {
  public:
    explicit HostCache(uint64_t budget) : budget_(budget) {}
    /// The cached brick (now the most recently used), or null.
    const Brick* find(uint32_t id);
    /// Keeps a copy, dropping the least recently used until it fits; a brick larger than the
    /// whole budget is not kept.
    void insert(uint32_t id, const Brick& brick);
    uint64_t bytes() const { return bytes_; }

  private:
    using Entry = std::pair<uint32_t, Brick>;
    uint64_t budget_, bytes_ = 0;
    std::list<Entry> order_;  ///< most recently used first
    std::unordered_map<uint32_t, std::list<Entry>::iterator> index_;
};

}  // namespace brickray::detail
