// The pieces of the writer's banded passes (brk_writer.cpp), for dense volumes whose planes
// are too wide for one pass in memory: the temporary file that carries a level's voxels to the
// next level's pass, and what the process holds and may hold.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <glm/glm.hpp>

namespace brickray::brk {

/// Resident bytes of this process now (/proc/self/statm; 0 where it cannot be read).
uint64_t residentBytes();
/// The machine's RAM in bytes.
uint64_t physicalMemoryBytes();

/// The voxels of one level, dims X*Y*Z of `voxelBytes` each, x fastest, in a temporary file
/// next to `nearPath` (the output). The file is unlinked as soon as it is made, so it is gone
/// when this object is, or the process, whatever happens. The pages stay in the page cache,
/// not in this process's memory. Errors are IoError(nearPath, ...).
class LevelFile {
  public:
    LevelFile(const std::string& nearPath, glm::ivec3 dims, size_t voxelBytes);
    ~LevelFile();
    LevelFile(const LevelFile&) = delete;
    LevelFile& operator=(const LevelFile&) = delete;

    glm::ivec3 dims() const { return dims_; }
    /// Writes rows [y0, y0 + rows) of plane z.
    void writeRows(int z, int y0, int rows, const void* voxels);
    /// Reads rows [y0, y1) of planes [z0, z0 + count), plane after plane.
    void readRows(int z0, int count, int y0, int y1, void* voxels) const;

  private:
    std::string path_;
    glm::ivec3 dims_;
    size_t voxelBytes_;
    int fd_ = -1;
};

}  // namespace brickray::brk
