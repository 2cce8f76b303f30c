// The sparse page entries on the host (page_directory.h). A stored block keeps all P^3 entries,
// padding beyond its level's grid included (never read: the shader clamps bricks to the grid),
// so that set() and get() are one index computation; compact() looks only inside the grid.
#include <brickray/residency/page_directory.h>

#include <algorithm>

#include <br_shared.h>
#include <brickray/core/error.h>

namespace brickray {

using namespace shared;

PageDirectory::PageDirectory(std::vector<PageExtent> levels, uint32_t fill, int blockEdge)
    : levels_(std::move(levels)), edge_(blockEdge) {
    BR_CHECK(!isStored(fill));
    BR_CHECK_GE(edge_, 1);
    glm::ivec3 entries(1, 1, 1);
    for (const PageExtent& l : levels_) {
        BR_CHECK_EQ(l.pageZ % edge_, 0);
        entries = {std::max(entries.x, l.grid.x), std::max(entries.y, l.grid.y),
                   std::max(entries.z, l.pageZ + l.grid.z)};
    }
    dirDims_ = (entries + edge_ - 1) / edge_;
    dir_.assign(size_t(dirDims_.x) * size_t(dirDims_.y) * size_t(dirDims_.z), fill);
}

bool PageDirectory::isStored(uint32_t dirEntry) {
    return br_dirIsBlock(dirEntry);
}

uint32_t PageDirectory::storedIndex(uint32_t dirEntry) {
    return dirEntry & ~BR_DIR_BLOCK;
}

size_t PageDirectory::dirIndex(glm::ivec3 b) const {
    return (size_t(b.z) * size_t(dirDims_.y) + size_t(b.y)) * size_t(dirDims_.x) + size_t(b.x);
}

void PageDirectory::set(glm::ivec3 p, uint32_t entry) {
    uint32_t& d = dir_[dirIndex(p / edge_)];
    if (!isStored(d)) {
        if (d == entry) return;
        // Store the block: every entry its uniform one, then the one that differs.
        uint32_t n = uint32_t(blockCount());
        BR_CHECK_LT(n, BR_DIR_BLOCK);
        blocks_.resize(blocks_.size() + blockEntries(), d);
        d = BR_DIR_BLOCK | n;
        grew_ = true;
    }
    glm::ivec3 o = p % edge_;
    size_t e = size_t(edge_);
    blocks_[storedIndex(d) * blockEntries() + (size_t(o.z) * e + size_t(o.y)) * e + size_t(o.x)] =
        entry;
}

uint32_t PageDirectory::get(glm::ivec3 p) const {
    uint32_t d = dir_[dirIndex(p / edge_)];
    if (!isStored(d)) return d;
    glm::ivec3 o = p % edge_;
    size_t e = size_t(edge_);
    return blocks_[storedIndex(d) * blockEntries() + (size_t(o.z) * e + size_t(o.y)) * e +
                   size_t(o.x)];
}

glm::ivec3 PageDirectory::validExtent(glm::ivec3 b) const {
    glm::ivec3 origin = b * edge_;
    for (const PageExtent& l : levels_) {
        if (origin.z < l.pageZ || origin.z >= l.pageZ + l.grid.z) continue;
        glm::ivec3 inLevel = origin - glm::ivec3(0, 0, l.pageZ);
        return glm::clamp(l.grid - inLevel, glm::ivec3(0), glm::ivec3(edge_));
    }
    return glm::ivec3(0);
}

bool PageDirectory::uniformEntry(glm::ivec3 b, uint32_t& entry) const {
    glm::ivec3 n = validExtent(b);
    if (n.x == 0 || n.y == 0 || n.z == 0) return false;  // padding only: leave it as it is
    const uint32_t* data = blockData(storedIndex(dir_[dirIndex(b)]));
    entry = data[0];
    if (isStored(entry)) return false;
    size_t e = size_t(edge_);
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x)
                if (data[(size_t(z) * e + size_t(y)) * e + size_t(x)] != entry) return false;
    return true;
}

bool PageDirectory::compact() {
    grew_ = false;
    std::vector<uint32_t> kept;
    bool changed = false;
    for (int z = 0; z < dirDims_.z; ++z)
        for (int y = 0; y < dirDims_.y; ++y)
            for (int x = 0; x < dirDims_.x; ++x) {
                uint32_t& d = dir_[dirIndex({x, y, z})];
                if (!isStored(d)) continue;
                uint32_t entry = 0;
                if (uniformEntry({x, y, z}, entry)) {
                    d = entry;
                    changed = true;
                    continue;
                }
                const uint32_t* data = blockData(storedIndex(d));
                uint32_t n = uint32_t(kept.size() / blockEntries());
                changed |= n != storedIndex(d);
                kept.insert(kept.end(), data, data + blockEntries());
                d = BR_DIR_BLOCK | n;
            }
    blocks_ = std::move(kept);
    return changed;
}

}  // namespace brickray
