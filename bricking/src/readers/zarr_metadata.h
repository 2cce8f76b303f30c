/// @file zarr_metadata.h
/// A Zarr array's metadata (private to the Zarr reader): a .zarray (v2) or a zarr.json (v3) read
/// into one description of where the array's chunks are and how they are encoded, every size
/// checked against overflow and the chunk bound; and the JSON helpers the OME attributes are
/// read with, each failure an IoError naming the file and what it expected.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <brickray/core/volume.h>

#include "zarr_codecs.h"

namespace brickray::readers::zarr {

using nlohmann::json;

/// The largest size of an axis (of the shape, a chunk or a shard).
constexpr int64_t kMaxAxis = std::numeric_limits<int>::max() - 1;

// ---- JSON ----------------------------------------------------------------------------------

/// Member `key` of the object `node`, or an IoError saying that `where` lacks it.
const json& member(const std::string& path, const json& node, const char* key,
                   const std::string& where);
/// Member `key` of `node`, nullptr where it is absent or null.
const json* optionalMember(const json& node, const char* key);
/// `node` as JSON text, made printable (and cut) for a message.
std::string quoted(const json& node);
/// `node` as a string; IoError saying that `what` is not one otherwise.
std::string text(const std::string& path, const json& node, const std::string& what);
/// An array of whole numbers in [low, high], of `count` entries where count > 0.
std::vector<int64_t> wholeNumbers(const std::string& path, const json& node,
                                  const std::string& what, int64_t low, int64_t high,
                                  size_t count = 0);
/// An array of `count` finite numbers.
std::vector<double> realNumbers(const std::string& path, const json& node, const std::string& what,
                                size_t count);
/// The file `path` as a JSON object; IoError naming it and `what` it is otherwise.
json readObject(const std::string& path, const char* what);

// ---- types ---------------------------------------------------------------------------------

/// A stored number type: 'u', 'i' or 'f', its bytes and byte order.
struct ZarrType {
    char kind = 'u';
    int bytes = 1;
    bool bigEndian = false;
};

/// brickray's name of a stored type ("u8" ... "f64").
std::string typeName(ZarrType type);
/// The VoxelType a stored type is delivered as: exact where one holds every value, else f32.
VoxelType deliveredType(ZarrType type);
/// The nominal value range of a stored type (the bricker measures the real one).
void setNominalRange(VolumeDesc& desc, ZarrType type);

/// Calls `f(T(), D())` with T the stored C++ type and D the delivered one.
template <typename F>
void withTypes(ZarrType type, F&& f) {
    switch (type.kind * 16 + type.bytes) {
        case 'u' * 16 + 1:
            return f(uint8_t(), uint8_t());
        case 'i' * 16 + 1:
            return f(int8_t(), int16_t());
        case 'u' * 16 + 2:
            return f(uint16_t(), uint16_t());
        case 'i' * 16 + 2:
            return f(int16_t(), int16_t());
        case 'u' * 16 + 4:
            return f(uint32_t(), float());
        case 'i' * 16 + 4:
            return f(int32_t(), float());
        case 'f' * 16 + 4:
            return f(float(), float());
        default:
            return f(double(), float());
    }
}

// ---- arrays --------------------------------------------------------------------------------

/// One Zarr array: where its chunks are and how they are encoded.
struct ZarrArray {
    std::string folder;    ///< the array's folder, which holds its chunks
    std::string metaPath;  ///< its .zarray or zarr.json, named in errors
    int version = 2;
    std::vector<int64_t> shape, chunks;  ///< slowest axis first
    ZarrType type;
    /// The chunk's axes in the order its bytes lay them out, slowest first: 0..n-1 for C
    /// order, reversed for F order, a v3 transpose's permutation.
    std::vector<int> storedOrder;
    std::string keyPrefix;  ///< v3 default key encoding: "c" + separator
    char separator = '.';
    double fill = 0.0;
    Compressor compressor = Compressor::None;
    bool crc32c = false;                      ///< v3: a CRC-32C after the encoded bytes
    std::vector<std::string> dimensionNames;  ///< v3 dimension_names, empty where absent
    /// v3 sharding_indexed: the shape of a shard (one file of chunks, `chunks` its inner chunk
    /// shape), where its index lies and whether a CRC-32C follows it; empty where unsharded.
    std::vector<int64_t> shardShape;
    bool indexAtEnd = true, indexCrc32c = false;
};

/// The .zarray of the array in `folder` (Zarr v2).
ZarrArray readZarray(const std::string& folder);
/// The zarr.json `meta` (read from `path`) of the array in `folder` (Zarr v3).
ZarrArray readV3Array(const std::string& folder, const std::string& path, const json& meta);
/// The array in `folder`, of Zarr `version` 2 (its .zarray) or 3 (its zarr.json).
ZarrArray readArray(const std::string& folder, int version);

}  // namespace brickray::readers::zarr
