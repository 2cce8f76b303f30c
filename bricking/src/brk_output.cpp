#include "brk_output.h"

#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <brickray/core/error.h>

#include "brk_metadata.h"

namespace brickray::brk {
namespace {

std::string errnoText() {
    return std::strerror(errno);
}

/// The checks before the temporary is made: an existing output is refused without --force
/// (the message is the tool's), the rest is AtomicFile's.
const std::string& checkedOutput(const std::string& path, bool overwrite) {
    std::error_code ec;
    if (!overwrite && !std::filesystem::is_directory(path, ec) && std::filesystem::exists(path, ec))
        throw IoError(path, "output exists (refusing to overwrite it without --force)");
    return path;
}

}  // namespace

OutputFile::OutputFile(const std::string& path, bool overwrite, bool sync)
    : path_(path), file_(checkedOutput(path, overwrite), {.sync = sync, .replace = overwrite}) {
    // -1: not supported, buffered writes only
    directFd_ = ::open(file_.temporaryPath().c_str(), O_WRONLY | O_DIRECT | O_CLOEXEC);
}

OutputFile::~OutputFile() {
    if (directFd_ >= 0) ::close(directFd_);
}

void OutputFile::writeAt(uint64_t offset, const void* data, size_t size) {
    const char* bytes = static_cast<const char*>(data);
    while (size > 0) {
        ssize_t n = ::pwrite(file_.fd(), bytes, size, off_t(offset));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            if (n == 0) errno = ENOSPC;  // a write that makes no progress: the disk is full
            throw IoError(path_, "cannot write " + std::to_string(size) + " bytes at offset " +
                                     std::to_string(offset) + ": " + errnoText());
        }
        bytes += n, offset += uint64_t(n), size -= size_t(n);
    }
}

void OutputFile::writeGatherAt(uint64_t offset,
                               const std::vector<std::pair<const void*, size_t>>& pieces) {
    auto aligned = [](uint64_t v) { return v % kDirectAlignment == 0; };
    bool direct = directFd_ >= 0 && aligned(offset);
    for (const auto& [data, size] : pieces)
        direct = direct && aligned(reinterpret_cast<uintptr_t>(data)) && aligned(size);
    writeGather(direct ? directFd_ : file_.fd(), offset, pieces);
}

void OutputFile::writeGather(int fd, uint64_t offset,
                             const std::vector<std::pair<const void*, size_t>>& pieces) {
    std::vector<iovec> vectors;
    for (size_t first = 0; first < pieces.size();) {
        // At most IOV_MAX pieces per call; a short write resumes with plain writes.
        size_t count = std::min<size_t>(pieces.size() - first, IOV_MAX);
        vectors.clear();
        for (size_t i = first; i < first + count; ++i)
            vectors.push_back({const_cast<void*>(pieces[i].first), pieces[i].second});
        ssize_t n = ::pwritev(fd, vectors.data(), int(count), off_t(offset));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) n = 0;  // writeAt (buffered) finishes the pieces or reports the error
        size_t done = size_t(n);
        for (size_t i = first; i < first + count; ++i) {
            size_t size = pieces[i].second, skip = std::min(done, size);
            if (skip < size)
                writeAt(offset + skip, static_cast<const char*>(pieces[i].first) + skip,
                        size - skip);
            done -= skip;
            offset += size;
        }
        first += count;
    }
}

void OutputFile::readAt(uint64_t offset, void* data, size_t size) {
    char* bytes = static_cast<char*>(data);
    while (size > 0) {
        ssize_t n = ::pread(file_.fd(), bytes, size, off_t(offset));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
            throw IoError(path_, "cannot read back the temporary at offset " +
                                     std::to_string(offset) + ": " +
                                     (n == 0 ? "end of file" : errnoText()));
        bytes += n, offset += uint64_t(n), size -= size_t(n);
    }
}

void OutputFile::commit() {
    if (directFd_ >= 0) ::close(directFd_), directFd_ = -1;
    file_.commit();
}

ValueStats::ValueStats(VoxelType type)
    : type_(type), bucketCount_(type == VoxelType::U8 ? 256 : 65536) {}

ValueStats::Local& ValueStats::local() {
    Local& l = locals_.local();
    if (l.buckets.empty()) l.buckets.assign(bucketCount_, 0);
    return l;
}

size_t ValueStats::bucketOf(float v) const {
    switch (type_) {
        case VoxelType::U8:
        case VoxelType::U16:
            return size_t(v);  // level-0 values are already quantized to the type
        case VoxelType::I16:
            return size_t(int(v) + 32768);
        case VoxelType::F32:
            break;
    }
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    uint32_t key = (bits & 0x80000000u) ? ~bits : (bits | 0x80000000u);  // order-preserving
    return key >> 16;
}

double ValueStats::bucketValue(size_t bucket) const {
    switch (type_) {
        case VoxelType::U8:
        case VoxelType::U16:
            return double(bucket);
        case VoxelType::I16:
            return double(int(bucket) - 32768);
        case VoxelType::F32:
            break;
    }
    uint32_t key = (uint32_t(bucket) << 16) | 0x8000u;  // the middle of the bucket
    uint32_t bits = (key & 0x80000000u) ? (key & 0x7fffffffu) : ~key;
    float v;
    std::memcpy(&v, &bits, sizeof(v));
    return double(v);
}

void ValueStats::add(const float* values, size_t count) {
    Local& l = local();
    // Integer types hold quantized, finite values: index the buckets directly (the hot case).
    if (type_ == VoxelType::U8 || type_ == VoxelType::U16 || type_ == VoxelType::I16) {
        size_t offset = type_ == VoxelType::I16 ? 32768 : 0;
        for (size_t i = 0; i < count; ++i) {
            float v = values[i];
            l.lo = std::min(l.lo, v), l.hi = std::max(l.hi, v);
            ++l.buckets[size_t(int64_t(v) + int64_t(offset))];
        }
        return;
    }
    for (size_t i = 0; i < count; ++i) {
        float v = values[i];
        if (!std::isfinite(v)) continue;
        l.lo = std::min(l.lo, v), l.hi = std::max(l.hi, v);
        ++l.buckets[bucketOf(v)];
    }
}

template <typename T>
void ValueStats::addIntegers(Local& l, const T* values, size_t count, size_t offset) {
    // The range follows from the buckets in finish(); four interleaved sets of counters keep
    // runs of one value (the background) from waiting on the same counter.
    if constexpr (sizeof(T) == 1) {
        uint64_t* lane[4] = {l.buckets.data(), &l.lanes[0], &l.lanes[256], &l.lanes[512]};
        size_t i = 0;
        for (; i + 4 <= count; i += 4)
            for (size_t k = 0; k < 4; ++k) ++lane[k][values[i + k]];
        for (; i < count; ++i) ++lane[0][values[i]];
    } else {
        for (size_t i = 0; i < count; ++i)
            ++l.buckets[size_t(int64_t(values[i]) + int64_t(offset))];
    }
}

template <typename T>
void ValueStats::addIntegerInterior(const T* stored, const BrickLayout& layout, glm::ivec3 b,
                                    size_t offset) {
    BR_CHECK(type_ != VoxelType::F32);
    Local& l = local();
    if (sizeof(T) == 1 && l.lanes.empty()) l.lanes.assign(3 * 256, 0);
    l.integerCounts = true;
    glm::ivec3 size = layout.interiorSize(b);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            addIntegers(l, stored + layout.interiorIndex({0, y, z}), size_t(size.x), offset);
}

void ValueStats::addInterior(const uint8_t* stored, const BrickLayout& layout, glm::ivec3 b) {
    addIntegerInterior(stored, layout, b, 0);
}
void ValueStats::addInterior(const uint16_t* stored, const BrickLayout& layout, glm::ivec3 b) {
    addIntegerInterior(stored, layout, b, 0);
}
void ValueStats::addInterior(const int16_t* stored, const BrickLayout& layout, glm::ivec3 b) {
    addIntegerInterior(stored, layout, b, 32768);
}
void ValueStats::addInterior(const float* stored, const BrickLayout& layout, glm::ivec3 b) {
    glm::ivec3 size = layout.interiorSize(b);
    for (int z = 0; z < size.z; ++z)
        for (int y = 0; y < size.y; ++y)
            add(stored + layout.interiorIndex({0, y, z}), size_t(size.x));
}

void ValueStats::addRepeated(float value, size_t count) {
    if (!std::isfinite(value) || count == 0) return;
    Local& l = local();
    l.lo = std::min(l.lo, value), l.hi = std::max(l.hi, value);
    l.buckets[bucketOf(value)] += count;
}

BrkHistogram ValueStats::finish() const {
    BrkHistogram h;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    std::vector<std::vector<uint64_t>> buckets;
    for (const Local& l : locals_) {
        buckets.push_back(l.buckets);
        for (size_t i = 0; i < l.lanes.size(); ++i) buckets.back()[i % 256] += l.lanes[i];
    }
    size_t n = 0;
    for (const Local& l : locals_) {
        const std::vector<uint64_t>& counts = buckets[n++];
        lo = std::min(lo, l.lo), hi = std::max(hi, l.hi);
        if (!l.integerCounts) continue;
        // Counted without tracking the range: the lowest and highest non-empty buckets.
        for (size_t b = 0; b < counts.size(); ++b)
            if (counts[b] != 0) {
                lo = std::min(lo, float(bucketValue(b)));
                break;
            }
        for (size_t b = counts.size(); b-- > 0;)
            if (counts[b] != 0) {
                hi = std::max(hi, float(bucketValue(b)));
                break;
            }
    }
    h.counts.assign(kHistogramBins, 0);
    if (lo > hi) return h;  // no finite value: range (0, 0), all bins zero
    h.min = lo, h.max = hi;
    double width = (double(hi) - double(lo)) / kHistogramBins;
    for (const std::vector<uint64_t>& counts : buckets)
        for (size_t b = 0; b < counts.size(); ++b) {
            if (counts[b] == 0) continue;
            double v = std::clamp(bucketValue(b), h.min, h.max);
            int bin = width > 0 ? int((v - h.min) / width) : 0;
            h.counts[size_t(std::clamp(bin, 0, kHistogramBins - 1))] += counts[b];
        }
    return h;
}

}  // namespace brickray::brk
