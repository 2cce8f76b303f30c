// Checksums of the .brk format: XXH3-64 (seed 0) over stored bytes. XXH3 runs at memory
// speed, so checking every payload on every read costs little next to decoding it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace brickray::brk {

/// XXH3-64 of `size` bytes, seed 0.
uint64_t checksum(const void* data, size_t size);

/// XXH3-64 computed over several pieces in order (equal to checksum() of their concatenation).
class IncrementalChecksum {
  public:
    IncrementalChecksum();
    ~IncrementalChecksum();
    IncrementalChecksum(const IncrementalChecksum&) = delete;
    IncrementalChecksum& operator=(const IncrementalChecksum&) = delete;
    void update(const void* data, size_t size);
    uint64_t digest() const;

  private:
    void* state_;  // XXH3_state_t, kept out of the header so that xxhash.h stays private
};

}  // namespace brickray::brk
