/// @file raw.cpp
/// Headerless files: the geometry comes from ReaderOptions (--dims, --type, --endian,
/// --spacing, --header-bytes). Everything that can be checked is checked at open, in particular
/// that the file holds headerBytes + dims x type size bytes, so a wrong --dims is reported
/// before the first slab instead of as garbage.
#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

StoredType parseRawType(const std::string& path, const std::string& type) {
    if (type.empty()) throw InputError(path + ": --type required for raw (u8, u16, i16, f32)");
    if (type == "u8") return StoredType::U8;
    if (type == "u16") return StoredType::U16;
    if (type == "i16") return StoredType::I16;
    if (type == "f32") return StoredType::F32;
    throw InputError(path + ": unknown raw type '" + type + "' (use u8, u16, i16 or f32)");
}

bool parseEndian(const std::string& path, const std::string& endian) {
    if (endian == "little" || endian.empty()) return false;
    if (endian == "big") return true;
    throw InputError(path + ": unknown endian '" + endian + "' (use little or big)");
}

void requireRawGeometry(const std::string& path, const ReaderOptions& options) {
    glm::ivec3 d = options.dims;
    if (d.x <= 0 || d.y <= 0 || d.z <= 0)
        throw InputError(path + ": --dims X,Y,Z required for raw, each at least 1 (got " +
                         std::to_string(d.x) + "," + std::to_string(d.y) + "," +
                         std::to_string(d.z) + ")");
    glm::dvec3 s = options.spacing;
    if (!(s.x > 0.0 && s.y > 0.0 && s.z > 0.0))
        throw InputError(path + ": --spacing must be positive on every axis");
}

}  // namespace

std::unique_ptr<VolumeSource> openRaw(const std::string& path, const ReaderOptions& options) {
    requireRawGeometry(path, options);
    DenseLayout layout;
    layout.type = parseRawType(path, options.type);
    layout.bigEndian = parseEndian(path, options.endian);
    layout.dataOffset = options.headerBytes;
    requireFile(path);

    VolumeDesc desc;
    desc.dims = options.dims;
    desc.spacing = options.spacing;
    desc.type = deliveredType(layout);
    setNominalRange(desc, layout);
    requireValidDims(path, glm::i64vec3(desc.dims), "--dims");
    requireDataBytes(path, options.headerBytes, desc, layout.type);
    desc.source = describeSource("raw", path, desc, layout.bigEndian ? "big-endian" : "");
    return std::make_unique<DenseFileSource>(desc, layout, openPlainReader(path, 0));
}

}  // namespace brickray::readers
