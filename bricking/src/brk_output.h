// Writing side helpers of the .brk writer: the output file (a temporary next to the target,
// renamed into place only when complete, removed on any failure) and the level-0 value
// statistics (range and histogram) gathered slab by slab.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include <brickray/bricking/brk_file.h>
#include <brickray/core/atomic_file.h>
#include <brickray/core/volume.h>

namespace brickray::brk {

/// An AtomicFile (`path`.tmp-XXXXXX) written with pwrite and renamed to `path` by commit().
/// Until then the destructor removes the temporary, so a failure (or a crash before the
/// rename) never leaves a file under the final name. Errors are IoError(path, ...).
class OutputFile {
  public:
    /// Checks that the folder exists and that `path` does not (unless overwrite); `sync`:
    /// fsync before the rename.
    OutputFile(const std::string& path, bool overwrite, bool sync);
    ~OutputFile();
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    void writeAt(uint64_t offset, const void* data, size_t size);
    /// Writes the pieces one after the other from `offset` (pwritev: no copy into one buffer).
    /// Where the offset and every piece's address and size are multiples of kDirectAlignment,
    /// the write bypasses the page cache (O_DIRECT, where the file system allows it): copying
    /// into the page cache cost more CPU than all of the bricking of a u8 volume.
    void writeGatherAt(uint64_t offset, const std::vector<std::pair<const void*, size_t>>& pieces);
    static constexpr size_t kDirectAlignment = 4096;
    void readAt(uint64_t offset, void* data, size_t size);
    /// fsync (if sync), close and rename onto the final path.
    void commit();
    const std::string& path() const { return path_; }
    const std::string& temporaryPath() const { return file_.temporaryPath(); }

  private:
    void writeGather(int fd, uint64_t offset,
                     const std::vector<std::pair<const void*, size_t>>& pieces);

    std::string path_;
    AtomicFile file_;
    int directFd_ = -1;  // the temporary opened again with O_DIRECT (-1: not supported)
};

/// Range and histogram of stored level-0 values (NaN and infinities excluded), accumulated
/// from any thread. Integer types are counted exactly per value; f32 in 65536 buckets by the
/// top 16 bits of an order-preserving key (about 2^-7 relative resolution), rebinned at the
/// end.
class ValueStats {
  public:
    explicit ValueStats(VoxelType type);
    void add(const float* values, size_t count);
    /// The interior voxels of brick b (not the apron, not past the volume) from its stored
    /// block, in the storage type: level-0 values as stored, the hot path of the writer.
    void addInterior(const uint8_t* stored, const BrickLayout& layout, glm::ivec3 b);
    void addInterior(const uint16_t* stored, const BrickLayout& layout, glm::ivec3 b);
    void addInterior(const int16_t* stored, const BrickLayout& layout, glm::ivec3 b);
    void addInterior(const float* stored, const BrickLayout& layout, glm::ivec3 b);
    void addRepeated(float value, size_t count);
    /// The range (0, 0 when no finite value was seen) and kHistogramBins bins over it.
    BrkHistogram finish() const;

  private:
    struct Local {
        std::vector<uint64_t> buckets;
        std::vector<uint64_t> lanes;  // u8: three more sets of 256 counters (summed at the end)
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        bool integerCounts = false;  // buckets filled without tracking lo and hi
    };
    Local& local();
    template <typename T>
    void addIntegers(Local& l, const T* values, size_t count, size_t offset);
    template <typename T>
    void addIntegerInterior(const T* stored, const BrickLayout& layout, glm::ivec3 b,
                            size_t offset);
    size_t bucketOf(float v) const;
    double bucketValue(size_t bucket) const;

    VoxelType type_;
    size_t bucketCount_;
    tbb::enumerable_thread_specific<Local> locals_;
};

}  // namespace brickray::brk
