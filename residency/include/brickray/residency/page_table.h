/// @file page_table.h
/// The page table: one 32-bit entry per brick (empty, constant, resident or missing; the bit
/// layout and its encoding live once in shaders/br_shared.h for C++ and GLSL), kept sparse on
/// the host (PageDirectory) and on the GPU as two R32UI 3D textures the shader reads: the
/// directory, one entry per block of BR_PAGE_BLOCK^3 entries, and the atlas of stored blocks.
/// Its memory follows the bricks that differ, not the box.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <brickray/core/gl.h>
#include <brickray/residency/page_directory.h>

namespace brickray {

/// A page table over `PageDirectory` entries; set() edits the host mirror, sync() uploads it.
class PageTable {
  public:
    /// One level of `gridDims` entries, all empty.
    explicit PageTable(glm::ivec3 gridDims);
    /// The entries of `entries` (whose block edge must be BR_PAGE_BLOCK, the shader's).
    explicit PageTable(PageDirectory entries);
    /// Entries per axis of the (stacked) page space.
    glm::ivec3 gridDims() const { return entries_.pageDims(); }
    /// The host entry of the brick at page-table coordinates `brick` (synced by sync()).
    void set(glm::ivec3 brick, uint32_t entry);
    uint32_t get(glm::ivec3 brick) const { return entries_.get(brick); }
    const PageDirectory& entries() const { return entries_; }
    /// Uploads what changed since the last sync (after compacting, when a block was stored).
    void sync();
    /// Binds the directory at BR_UNIT_PAGE_TABLE and the block atlas at BR_UNIT_PAGE_BLOCKS.
    void bind() const;
    /// GPU bytes: the directory and the block atlas.
    size_t bytes() const { return directory_.bytes() + blocks_.bytes(); }
    /// The bytes sync() allocates for `entries` once compacted.
    static size_t bytesFor(const PageDirectory& entries);

    /// Padding, and the fallback of a missing brick with nothing resident at any level.
    static uint32_t emptyEntry();
    /// A brick of one value: index `constantIndex` of the constant-value texture.
    static uint32_t constantEntry(uint32_t constantIndex);
    /// A brick resident in the pool slot at `slotCoord` (in slots).
    static uint32_t residentEntry(glm::ivec3 slotCoord);
    /// A Data brick that is not resident: its id, and whether it is known bad (never requested).
    static uint32_t missingEntry(uint32_t id, bool bad = false);

  private:
    /// Re-creates the atlas for the stored blocks and marks everything for upload.
    void rebuild();

    PageDirectory entries_;
    gl::Texture directory_;
    gl::Texture blocks_;
    glm::ivec3 atlasBlocks_{0};         ///< blocks per axis of the atlas
    std::vector<uint8_t> dirtyBlocks_;  ///< per stored block: changed since the last upload
    bool dirtyDirectory_ = true;
};

}  // namespace brickray
