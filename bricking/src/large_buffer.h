// Large working buffers of the slab-wise writer that are neither zeroed nor copied: the plane
// rings (tens of MiB, read into before they are read) and the per-brick payload slots
// (page-aligned, so that a row of them can be written with O_DIRECT).
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

namespace brickray::brk {

/// An uninitialised array of T, aligned to `alignment` bytes (a power of two, at least
/// alignof(T)). Buffers of 2 MiB and more are offered to transparent huge pages: this
/// machine's page faults cost more than filling the page. Grows by reallocation without
/// keeping the contents.
template <typename T>
class LargeBuffer {
  public:
    explicit LargeBuffer(size_t alignment = 64) : alignment_(alignment) {}
    LargeBuffer(size_t count, size_t alignment) : alignment_(alignment) { reserve(count); }

    /// Room for at least `count` values (the old contents are lost when it grows).
    void reserve(size_t count) {
        if (count <= capacity_) return;
        constexpr size_t kHuge = size_t(2) << 20;
        size_t bytes = count * sizeof(T);
        size_t alignment = bytes >= kHuge ? std::max(alignment_, kHuge) : alignment_;
        bytes = (bytes + alignment - 1) / alignment * alignment;
        void* p = std::aligned_alloc(alignment, bytes);
        if (!p) throw std::bad_alloc();
        if (bytes >= kHuge) ::madvise(p, bytes, MADV_HUGEPAGE);  // a hint: failure is harmless
        data_.reset(static_cast<T*>(p));
        capacity_ = bytes / sizeof(T);
    }
    size_t capacity() const { return capacity_; }
    T* data() { return data_.get(); }
    const T* data() const { return data_.get(); }

  private:
    struct Free {
        void operator()(T* p) const { std::free(p); }
    };
    size_t alignment_;
    size_t capacity_ = 0;
    std::unique_ptr<T, Free> data_;
};

}  // namespace brickray::brk
