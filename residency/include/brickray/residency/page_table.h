/// @file page_table.h
/// The page table: one 32-bit entry per brick (empty, constant, resident or missing; the bit
/// layout and its encoding live once in shaders/br_shared.h for C++ and GLSL), an R32UI 3D
/// texture the shader reads, mirrored on the host where the residency manager edits it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <brickray/core/gl.h>

namespace brickray {

/// A page table of `gridDims` entries, all empty at first; set() edits the host mirror, sync()
/// uploads it.
class PageTable {
  public:
    explicit PageTable(glm::ivec3 gridDims);
    glm::ivec3 gridDims() const { return gridDims_; }
    /// The host entry of the brick at page-table coordinates `brick` (synced by sync()).
    void set(glm::ivec3 brick, uint32_t entry);
    uint32_t get(glm::ivec3 brick) const;
    /// Uploads the host mirror.
    void sync();
    const gl::Texture& texture() const { return texture_; }
    size_t bytes() const { return texture_.bytes(); }

    /// Padding, and the fallback of a missing brick with nothing resident at any level.
    static uint32_t emptyEntry();
    /// A brick of one value: index `constantIndex` of the constant-value texture.
    static uint32_t constantEntry(uint32_t constantIndex);
    /// A brick resident in the pool slot at `slotCoord` (in slots).
    static uint32_t residentEntry(glm::ivec3 slotCoord);
    /// A Data brick that is not resident: its id, and whether it is known bad (never requested).
    static uint32_t missingEntry(uint32_t id, bool bad = false);

  private:
    glm::ivec3 gridDims_;
    std::vector<uint32_t> entries_;
    gl::Texture texture_;
};

}  // namespace brickray
