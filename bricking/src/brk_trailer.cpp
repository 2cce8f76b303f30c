#include "brk_trailer.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>

#include "brk_metadata.h"
#include "checksum.h"

namespace brickray::brk {
namespace {

/// The index was written in pieces as rows completed, level by level interleaved; read it
/// back in order to checksum it (about 1/60 of the level-0 bytes of a u8 volume, and
/// normally still in the page cache).
uint64_t indexChecksum(OutputFile& out, const FileSections& sections) {
    IncrementalChecksum sum;
    std::vector<uint8_t> chunk(1 << 20);
    for (uint64_t at = 0; at < sections.indexSize; at += chunk.size()) {
        size_t n = size_t(std::min<uint64_t>(chunk.size(), sections.indexSize - at));
        out.readAt(sections.indexOffset + at, chunk.data(), n);
        sum.update(chunk.data(), n);
    }
    return sum.digest();
}

}  // namespace

uint64_t writeTrailer(OutputFile& out, const BrkMetadata& metadata,
                      const std::vector<LevelEntry>& directory, const FileSections& sections) {
    std::string json = metadataToJson(metadata);
    uint64_t metadataOffset = sections.regionOffset + sections.regionSize;
    out.writeAt(metadataOffset, json.data(), json.size());
    out.writeAt(sections.indexOffset, directory.data(), directory.size() * sizeof(LevelEntry));

    FileHeader h{};
    std::memcpy(h.magic, kMagic, sizeof(h.magic));
    h.version = kVersion;
    h.headerSize = sizeof(FileHeader);
    h.indexOffset = sections.indexOffset, h.indexSize = sections.indexSize;
    h.indexChecksum = indexChecksum(out, sections);
    h.metadataOffset = metadataOffset, h.metadataSize = json.size();
    h.metadataChecksum = checksum(json.data(), json.size());
    h.payloadOffset = sections.payloadOffset;
    h.regionOffset = sections.regionOffset, h.regionSize = sections.regionSize;
    h.regionChecksum = sections.regionChecksum;
    h.fileSize = metadataOffset + json.size();
    h.levelCount = uint32_t(directory.size());
    h.payloadAlignment = sections.payloadAlignment;
    h.headerChecksum = checksum(&h, offsetof(FileHeader, headerChecksum));
    out.writeAt(0, &h, sizeof(h));
    return h.fileSize;
}

}  // namespace brickray::brk
