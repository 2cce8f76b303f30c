/// @file vdb_check.h
/// A walk over an OpenVDB file's structure that bounds every length and count by the bytes
/// the file has, before OpenVDB (which trusts them) reads it. See vdb_check.cpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace brickray::readers {

/// One grid descriptor as the check read it.
struct VdbGridEntry {
    std::string uniqueName;  ///< the name as stored ("name\x1eN" for a repeated name)
    std::string gridName;    ///< the name without the "\x1eN" suffix
    std::string type;        ///< the tree type, without "_HalfFloat"
    /// The type ended in "_HalfFloat". OpenVDB reads the tree by the grid's metadata
    /// "is_saved_as_half_float" instead, and so does the check.
    bool half = false;
    std::string instanceParent;  ///< a grid sharing another's tree names it; else empty
    uint64_t gridPos = 0, blockPos = 0, endPos = 0;  ///< byte offsets (files with offsets)
};

/// Where a length or count field lies in the file (for tests that corrupt each one).
struct VdbField {
    uint64_t offset = 0;
    uint32_t bytes = 0;
    bool allOnesMeansNone = false;  ///< 0xffffffff is valid: "no array" (delayed-load sizes)
};

/// What checkVdbFile() found, for checkVdbGrid().
struct VdbLayout {
    uint32_t fileVersion = 0;
    bool hasGridOffsets = true;  ///< false: io::Stream format, every grid walked already
    std::vector<VdbGridEntry> grids;
};

/// Walks the header, the file metadata, the grid descriptors and every grid's compression
/// flags, metadata and transform (in a file without grid offsets, every grid whole, as
/// io::File::open reads them). Throws IoError naming `path` and the field that does not fit.
/// Needs openvdb::initialize() (it asks OpenVDB's registries which types are known). Every
/// length and count field read is appended to `fields` when given.
VdbLayout checkVdbFile(const std::string& path, std::vector<VdbField>* fields = nullptr);

/// Walks the topology and buffers of every grid io::File::readGrid(name) may read: the grids
/// that name can find and, for an instance, its parent's. Throws IoError.
void checkVdbGrid(const std::string& path, const VdbLayout& layout, const std::string& name,
                  std::vector<VdbField>* fields = nullptr);

}  // namespace brickray::readers
