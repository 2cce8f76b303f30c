#include "host_cache.h"

namespace brickray::detail {

const Brick* HostCache::find(uint32_t id) {
    auto it = index_.find(id);
    if (it == index_.end()) return nullptr;
    order_.splice(order_.begin(), order_, it->second);
    return &it->second->second;
}

void HostCache::insert(uint32_t id, const Brick& brick) {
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

}  // namespace brickray::detail
