// The page table on the GPU (page_table.h). The atlas holds the stored blocks in rows and sheets
// chosen from the block count alone, so that the budget (residencyTableBytes) predicts its size
// before any upload.
#include <brickray/residency/page_table.h>

#include <algorithm>
#include <string>

#include <br_shared.h>
#include <brickray/core/error.h>

namespace brickray {

using namespace shared;

namespace {
/// Atlas edge in texels: GL 4.5's least GL_MAX_3D_TEXTURE_SIZE, so that every driver takes it.
constexpr int kAtlasMaxTexels = 2048;

/// Blocks per axis of an atlas of `count` blocks (at least one, so that a sampler is bound):
/// as few sheets along z as the edge allows, each sheet the rows of blocks that leave the
/// fewest blocks unused.
glm::ivec3 atlasArrangement(size_t count) {
    int64_t perAxis = kAtlasMaxTexels / BR_PAGE_BLOCK;
    int64_t n = int64_t(std::max<size_t>(count, 1));
    int64_t z = (n + perAxis * perAxis - 1) / (perAxis * perAxis);
    if (z > perAxis)
        throw GlError("the page table's " + std::to_string(count) +
                      " blocks exceed one block atlas");
    int64_t sheet = (n + z - 1) / z, bestX = perAxis;
    for (int64_t x = (sheet + perAxis - 1) / perAxis; x <= std::min(sheet, perAxis); ++x)
        if (x * ((sheet + x - 1) / x) < bestX * ((sheet + bestX - 1) / bestX)) bestX = x;
    return {int(bestX), int((sheet + bestX - 1) / bestX), int(z)};
}

glm::ivec3 blockCoord(glm::ivec3 arrangement, size_t n) {
    size_t ax = size_t(arrangement.x), ay = size_t(arrangement.y);
    return {int(n % ax), int((n / ax) % ay), int(n / (ax * ay))};
}
}  // namespace

PageTable::PageTable(glm::ivec3 gridDims)
    : PageTable(PageDirectory({{gridDims, 0}}, emptyEntry(), BR_PAGE_BLOCK)) {}

PageTable::PageTable(PageDirectory entries) : entries_(std::move(entries)) {
    BR_CHECK_EQ(entries_.blockEdge(), BR_PAGE_BLOCK);
    if (entries_.grew()) entries_.compact();
    directory_ = gl::Texture(entries_.dirDims(), gl::Format::R32UI, false);
    rebuild();
}

void PageTable::set(glm::ivec3 b, uint32_t entry) {
    entries_.set(b, entry);
    if (entries_.grew()) return;  // a block was stored: sync() compacts and uploads everything
    uint32_t d = entries_.directoryEntry(b / BR_PAGE_BLOCK);
    if (PageDirectory::isStored(d)) dirtyBlocks_[PageDirectory::storedIndex(d)] = 1;
}

void PageTable::rebuild() {
    atlasBlocks_ = atlasArrangement(entries_.blockCount());
    glm::ivec3 texels = atlasBlocks_ * BR_PAGE_BLOCK;
    if (blocks_.size() != texels) blocks_ = gl::Texture(texels, gl::Format::R32UI, false);
    dirtyBlocks_.assign(entries_.blockCount(), 1);
    dirtyDirectory_ = true;
}

void PageTable::sync() {
    if (entries_.grew()) {
        entries_.compact();
        rebuild();
    }
    if (dirtyDirectory_) {
        // Stored blocks by their place in the atlas, uniform ones as they are.
        glm::ivec3 dims = entries_.dirDims();
        std::vector<uint32_t> texels;
        texels.reserve(size_t(dims.x) * size_t(dims.y) * size_t(dims.z));
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x) {
                    uint32_t d = entries_.directoryEntry({x, y, z});
                    if (PageDirectory::isStored(d))
                        d = br_encodeDirBlock(
                            glm::uvec3(blockCoord(atlasBlocks_, PageDirectory::storedIndex(d))));
                    texels.push_back(d);
                }
        directory_.upload(glm::ivec3(0), dims, texels.data());
        dirtyDirectory_ = false;
    }
    glm::ivec3 edge(BR_PAGE_BLOCK);
    for (size_t n = 0; n < dirtyBlocks_.size(); ++n) {
        if (!dirtyBlocks_[n]) continue;
        blocks_.upload(blockCoord(atlasBlocks_, n) * BR_PAGE_BLOCK, edge, entries_.blockData(n));
        dirtyBlocks_[n] = 0;
    }
}

void PageTable::bind() const {
    directory_.bindSampler(BR_UNIT_PAGE_TABLE);
    blocks_.bindSampler(BR_UNIT_PAGE_BLOCKS);
}

size_t PageTable::bytesFor(const PageDirectory& entries) {
    glm::ivec3 d = entries.dirDims();
    glm::ivec3 a = atlasArrangement(entries.blockCount());
    size_t dirEntries = size_t(d.x) * size_t(d.y) * size_t(d.z);
    size_t blocks = size_t(a.x) * size_t(a.y) * size_t(a.z);
    return (dirEntries + blocks * entries.blockEntries()) * gl::formatSize(gl::Format::R32UI);
}

uint32_t PageTable::emptyEntry() {
    return br_encodeEntry(BR_PAGE_EMPTY, 0u);
}

uint32_t PageTable::constantEntry(uint32_t index) {
    BR_CHECK_LE(index, BR_PAGE_PAYLOAD_MASK);
    return br_encodeEntry(BR_PAGE_CONSTANT, index);
}

uint32_t PageTable::missingEntry(uint32_t id, bool bad) {
    BR_CHECK_LE(id, BR_MISSING_ID_MASK);
    return br_encodeEntry(BR_PAGE_MISSING, id | (bad ? BR_MISSING_BAD : 0u));
}

uint32_t PageTable::residentEntry(glm::ivec3 s) {
    BR_CHECK(glm::all(glm::greaterThanEqual(s, glm::ivec3(0))) &&
             glm::all(glm::lessThanEqual(s, glm::ivec3(int(BR_SLOT_COORD_MASK)))));
    return br_encodeSlot(glm::uvec3(s));
}

}  // namespace brickray
