// Large working buffers of the slab-wise writer that are neither zeroed nor copied: the plane
// rings (tens of MiB, read into before they are read) and the per-brick payload slots
// (page-aligned, so that a row of them can be written with O_DIRECT).
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

namespace brickray::brk {

/// An uninitialised array of T, aligned to `alignment` bytes (a power of two, at least
/// alignof(T)). Buffers of 2 MiB and more are offered to transparent huge pages: this
/// machine's page faults cost more than filling the page. Buffers of 128 KiB and more are
/// mapped from the kernel and unmapped when freed, so that memory freed by one stage (a level's
/// window, a band's slots) goes back at once instead of staying in the allocator's heap, where
/// buffers of other sizes could not reuse it. Grows by reallocation without keeping the
/// contents.
template <typename T>
class LargeBuffer {
  public:
    explicit LargeBuffer(size_t alignment = 64) : alignment_(alignment) {}
    LargeBuffer(size_t count, size_t alignment) : alignment_(alignment) { reserve(count); }

    /// Room for at least `count` values (the old contents are lost when it grows).
    void reserve(size_t count) {
        if (count <= capacity_) return;
        constexpr size_t kHuge = size_t(2) << 20, kMapped = size_t(128) << 10;
        size_t bytes = count * sizeof(T);
        size_t alignment = bytes >= kHuge ? std::max(alignment_, kHuge) : alignment_;
        bytes = (bytes + alignment - 1) / alignment * alignment;
        data_.reset();
        void* p = bytes >= kMapped ? map(bytes, alignment) : std::aligned_alloc(alignment, bytes);
        if (!p) throw std::bad_alloc();
        if (bytes >= kHuge) ::madvise(p, bytes, MADV_HUGEPAGE);  // a hint: failure is harmless
        data_ = std::unique_ptr<T, Free>(static_cast<T*>(p), Free{bytes >= kMapped ? bytes : 0});
        capacity_ = bytes / sizeof(T);
    }
    size_t capacity() const { return capacity_; }
    T* data() { return data_.get(); }
    const T* data() const { return data_.get(); }

  private:
    /// `bytes` (a multiple of the page) of zero pages at a multiple of `alignment`; null when
    /// the kernel refuses.
    static void* map(size_t bytes, size_t alignment) {
        const size_t page = size_t(::sysconf(_SC_PAGESIZE));
        bytes = (bytes + page - 1) / page * page;
        const size_t extra = alignment > page ? alignment : 0;
        void* raw = ::mmap(nullptr, bytes + extra, PROT_READ | PROT_WRITE,
                           MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (raw == MAP_FAILED) return nullptr;
        auto* first = static_cast<char*>(raw);
        auto* start = reinterpret_cast<char*>((reinterpret_cast<uintptr_t>(first) + alignment - 1) /
                                              alignment * alignment);
        if (alignment <= page) start = first;
        if (start > first) ::munmap(first, size_t(start - first));  // the head and the tail
        if (first + bytes + extra > start + bytes)
            ::munmap(start + bytes, size_t(first + bytes + extra - (start + bytes)));
        return start;
    }
    struct Free {
        size_t mappedBytes = 0;  ///< 0: from aligned_alloc
        void operator()(T* p) const {
            if (mappedBytes > 0)
                ::munmap(p, mappedBytes);
            else
                std::free(p);
        }
    };
    size_t alignment_;
    size_t capacity_ = 0;
    std::unique_ptr<T, Free> data_;
};

}  // namespace brickray::brk
