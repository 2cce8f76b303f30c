#include <brickray/residency/page_table.h>

#include <br_shared.h>
#include <brickray/core/error.h>

namespace brickray {

using namespace shared;

PageTable::PageTable(glm::ivec3 gridDims)
    : gridDims_(gridDims),
      entries_(size_t(gridDims.x) * size_t(gridDims.y) * size_t(gridDims.z), emptyEntry()),
      texture_(gridDims, gl::Format::R32UI, false) {
    sync();
}

void PageTable::set(glm::ivec3 b, uint32_t entry) {
    entries_[(size_t(b.z) * size_t(gridDims_.y) + size_t(b.y)) * size_t(gridDims_.x) +
             size_t(b.x)] = entry;
}

uint32_t PageTable::get(glm::ivec3 b) const {
    return entries_[(size_t(b.z) * size_t(gridDims_.y) + size_t(b.y)) * size_t(gridDims_.x) +
                    size_t(b.x)];
}

void PageTable::sync() {
    texture_.upload(glm::ivec3(0), gridDims_, entries_.data());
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
