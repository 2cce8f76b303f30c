#include "brk_bands.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <brickray/core/error.h>

namespace brickray::brk {

uint64_t residentBytes() {
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return 0;
    unsigned long long size = 0, resident = 0;
    int n = std::fscanf(f, "%llu %llu", &size, &resident);
    std::fclose(f);
    return n == 2 ? uint64_t(resident) * uint64_t(::sysconf(_SC_PAGESIZE)) : 0;
}

uint64_t physicalMemoryBytes() {
    long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    return pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : 0;
}

LevelFile::LevelFile(const std::string& nearPath, glm::ivec3 dims, size_t voxelBytes)
    : path_(nearPath), dims_(dims), voxelBytes_(voxelBytes) {
    std::string name = nearPath + ".level-XXXXXX";
    std::vector<char> buffer(name.begin(), name.end());
    buffer.push_back('\0');
    fd_ = ::mkstemp(buffer.data());
    if (fd_ < 0)
        throw IoError(nearPath, std::string("cannot make a temporary level file beside it: ") +
                                    std::strerror(errno));
    ::unlink(buffer.data());
}

LevelFile::~LevelFile() {
    if (fd_ >= 0) ::close(fd_);
}

namespace {

void transfer(bool write, int fd, const std::string& path, uint64_t offset, uint8_t* bytes,
              size_t size) {
    while (size > 0) {
        ssize_t n = write ? ::pwrite(fd, bytes, size, off_t(offset))
                          : ::pread(fd, bytes, size, off_t(offset));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
            throw IoError(path, std::string("temporary level file: cannot ") +
                                    (write ? "write" : "read") + " at byte " +
                                    std::to_string(offset) + ": " +
                                    (n < 0 ? std::strerror(errno) : "unexpected end"));
        bytes += n, size -= size_t(n), offset += uint64_t(n);
    }
}

}  // namespace

void LevelFile::writeRows(int z, int y0, int rows, const void* voxels) {
    const uint64_t row = uint64_t(dims_.x) * voxelBytes_;
    const uint64_t at = (uint64_t(z) * uint64_t(dims_.y) + uint64_t(y0)) * row;
    transfer(true, fd_, path_, at, static_cast<uint8_t*>(const_cast<void*>(voxels)),
             size_t(rows) * size_t(row));
}

void LevelFile::readRows(int z0, int count, int y0, int y1, void* voxels) const {
    const uint64_t row = uint64_t(dims_.x) * voxelBytes_;
    const size_t band = size_t(y1 - y0) * size_t(row);
    auto* out = static_cast<uint8_t*>(voxels);
    for (int i = 0; i < count; ++i) {
        const uint64_t at = (uint64_t(z0 + i) * uint64_t(dims_.y) + uint64_t(y0)) * row;
        transfer(false, fd_, path_, at, out + size_t(i) * band, band);
    }
}

}  // namespace brickray::brk
