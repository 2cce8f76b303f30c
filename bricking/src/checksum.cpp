#include "checksum.h"

#include <new>

#include <xxhash.h>

namespace brickray::brk {

uint64_t checksum(const void* data, size_t size) {
    return XXH3_64bits(data, size);
}

IncrementalChecksum::IncrementalChecksum() : state_(XXH3_createState()) {
    if (!state_) throw std::bad_alloc();
    XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_));
}

IncrementalChecksum::~IncrementalChecksum() {
    XXH3_freeState(static_cast<XXH3_state_t*>(state_));
}

void IncrementalChecksum::update(const void* data, size_t size) {
    XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), data, size);
}

uint64_t IncrementalChecksum::digest() const {
    return XXH3_64bits_digest(static_cast<const XXH3_state_t*>(state_));
}

}  // namespace brickray::brk
