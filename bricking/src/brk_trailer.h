// The end of writing a .brk file: what is known only once every payload is out. The metadata
// JSON goes after the payloads and the region section, the level directory at the start of the
// index, and the header, which checksums the index, the regions and the metadata, is written
// last and seals the file. Apart from
// the bricker (brk_writer.cpp): it does not depend on the storage type, and it is the one place
// that fills a FileHeader.
#pragma once

#include <cstdint>
#include <vector>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_format.h>

#include "brk_output.h"

namespace brickray::brk {

/// Where the sections planned before any voxel was read lie, and where the payloads end.
struct FileSections {
    uint64_t indexOffset = 0;    ///< the level directory, then each level's tables
    uint64_t indexSize = 0;      ///< bytes, already written except for the directory
    uint64_t payloadOffset = 0;  ///< first payload byte
    uint64_t regionOffset = 0;   ///< the region section, right after the last payload
    uint64_t regionSize = 0;     ///< bytes, already written: the metadata follows
    uint64_t regionChecksum = 0;
    uint32_t payloadAlignment = 0;
};

/// Writes the metadata after the region section, the level directory, then the header; returns
/// the file's size. Reads the index back to checksum it (it was written in pieces, rows of all
/// levels interleaved).
uint64_t writeTrailer(OutputFile& out, const BrkMetadata& metadata,
                      const std::vector<LevelEntry>& directory, const FileSections& sections);

}  // namespace brickray::brk
