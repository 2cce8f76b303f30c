/// @file page_directory.h
/// The host side of the sparse page table (Hadwiger et al. 2012, "Interactive volume
/// exploration of petascale microscopy data streams using a visualization-driven virtual memory
/// approach"): each level's brick grid is cut into blocks of P^3 page entries; a block whose
/// entries are all one Empty or Constant entry is that entry alone (a uniform block, no storage),
/// any other block is stored. Stored blocks exist only where bricks differ: around Data bricks
/// and where Constant values change. PageTable uploads it as a directory texture and an atlas of
/// the stored blocks (the directory encoding is br_shared.h's, beside the page entries').
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace brickray {

/// Where one level's bricks lie in the stacked page space: its grid, from z = `pageZ` (a
/// multiple of the block edge, so that no block holds two levels).
struct PageExtent {
    glm::ivec3 grid{0};
    int pageZ = 0;
};

/// The page entries of every level, stored by blocks of `blockEdge()`^3 where they differ.
class PageDirectory {
  public:
    /// Every entry `fill` (an Empty or Constant entry: uniform blocks hold no other kind).
    PageDirectory(std::vector<PageExtent> levels, uint32_t fill, int blockEdge);
    int blockEdge() const { return edge_; }
    /// Entries per axis of the stacked page space (z: up to the last level's aligned end).
    glm::ivec3 pageDims() const { return dirDims_ * edge_; }
    /// Blocks per axis, one directory entry each.
    glm::ivec3 dirDims() const { return dirDims_; }
    /// Sets the entry at stacked page coordinates `p`; a uniform block that gets another entry
    /// is stored from then on (until compact()).
    void set(glm::ivec3 p, uint32_t entry);
    uint32_t get(glm::ivec3 p) const;
    /// Turns stored blocks whose entries inside their level are all one Empty or Constant entry
    /// back into uniform blocks and renumbers the rest densely. Returns whether anything changed.
    bool compact();
    /// Whether set() stored a block since the last compact().
    bool grew() const { return grew_; }
    /// Stored blocks.
    size_t blockCount() const { return blocks_.size() / blockEntries(); }
    /// The directory entry of block `b` (uniform: the page entry itself; stored: its number).
    uint32_t directoryEntry(glm::ivec3 b) const { return dir_[dirIndex(b)]; }
    /// Whether a directory entry is a stored block, and which.
    static bool isStored(uint32_t dirEntry);
    static uint32_t storedIndex(uint32_t dirEntry);
    /// Block n's P^3 entries, x fastest (one box of the block atlas).
    const uint32_t* blockData(size_t n) const { return &blocks_[n * blockEntries()]; }
    size_t blockEntries() const { return size_t(edge_) * size_t(edge_) * size_t(edge_); }

  private:
    size_t dirIndex(glm::ivec3 b) const;
    /// The entries of block `b` inside its level's grid, per axis (zero outside every level).
    glm::ivec3 validExtent(glm::ivec3 b) const;
    /// Whether the stored block `b` holds one Empty or Constant entry inside its level; which.
    bool uniformEntry(glm::ivec3 b, uint32_t& entry) const;

    std::vector<PageExtent> levels_;
    int edge_;
    glm::ivec3 dirDims_{0};
    std::vector<uint32_t> dir_;     ///< per block: a uniform entry, or stored flag | number
    std::vector<uint32_t> blocks_;  ///< stored blocks, P^3 entries each
    bool grew_ = false;
};

/// Rounds `n` up to a multiple of `edge`.
inline int roundUpTo(int n, int edge) {
    return (n + edge - 1) / edge * edge;
}

}  // namespace brickray
