#include "checksum.h"

#include <new>

#include <xxhash.h>

namespace brickray::brk {

uint64_t checksum(const void* data, size_t size) {
    return XXH3_64bits(data, size);
}

StreamingChecksum::StreamingChecksum() : state_(XXH3_createState()) {
    if (!state_) throw std::bad_alloc();
    XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_));
}

StreamingChecksum::~StreamingChecksum() {
    XXH3_freeState(static_cast<XXH3_state_t*>(state_));
}

void StreamingChecksum::update(const void* data, size_t size) {
    XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), data, size);
}

uint64_t StreamingChecksum::digest() const {
    return XXH3_64bits_digest(static_cast<const XXH3_state_t*>(state_));
}

}  // namespace brickray::brk
