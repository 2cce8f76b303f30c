/// @file zarr_metadata.cpp
/// Zarr array metadata: v2's .zarray (dtype strings, order, dimension_separator, compressor,
/// fill_value) and v3's zarr.json (data_type, the regular chunk grid, chunk key encodings, the
/// codec chain of transpose, bytes, a compressor and crc32c, or sharding_indexed around one).
/// Only what brickray can read is accepted; anything else is refused by name, never guessed.
#include "zarr_metadata.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>

#include <brickray/core/error.h>
#include <brickray/core/json_file.h>

namespace brickray::readers::zarr {
namespace {

namespace fs = std::filesystem;

/// Chunks above this are refused: libblosc and zlib count in 32 bits, and one chunk is held
/// decoded besides the layer.
constexpr uint64_t kMaxChunkBytes = uint64_t(1) << 30;
/// The chunks per shard above which an index is refused (16 bytes each: 256 MiB).
constexpr uint64_t kMaxShardChunks = uint64_t(1) << 24;

/// A whole number in [low, high] (a JSON integer, or a float with no fraction).
int64_t wholeNumber(const std::string& path, const json& node, const std::string& what, int64_t low,
                    int64_t high) {
    bool ok = false;
    int64_t value = 0;
    if (node.is_number_unsigned()) {
        const uint64_t u = node.get<uint64_t>();
        ok = u <= uint64_t(high), value = ok ? int64_t(u) : 0;
    } else if (node.is_number_integer()) {
        value = node.get<int64_t>(), ok = true;
    } else if (node.is_number_float()) {
        const double d = node.get<double>();
        ok = d >= double(low) && d <= double(high) && d == std::floor(d);
        value = ok ? int64_t(d) : 0;
    }
    if (!ok || value < low || value > high)
        throw IoError(path, what + " is " + quoted(node) + ": expected a whole number in [" +
                                std::to_string(low) + ", " + std::to_string(high) + "]");
    return value;
}

bool readable(ZarrType type) {
    if (type.kind == 'f') return type.bytes == 4 || type.bytes == 8;
    return (type.kind == 'u' || type.kind == 'i') &&
           (type.bytes == 1 || type.bytes == 2 || type.bytes == 4);
}

/// A v2 dtype string ("<u2", ">f4", "|u1"), nullopt where it is not one brickray reads.
std::optional<ZarrType> parseV2Dtype(const std::string& dtype) {
    if (dtype.size() < 3 || std::string_view("<>|").find(dtype[0]) == std::string_view::npos)
        return std::nullopt;
    ZarrType type;
    type.kind = dtype[1];
    type.bigEndian = dtype[0] == '>';
    const std::string_view size = std::string_view(dtype).substr(2);
    if (size != "1" && size != "2" && size != "4" && size != "8") return std::nullopt;
    type.bytes = size[0] - '0';
    if (!readable(type) || (dtype[0] == '|' && type.bytes != 1)) return std::nullopt;
    return type;
}

/// A v3 data_type name ("uint16", "float32"), nullopt where it is not one brickray reads.
std::optional<ZarrType> parseV3Type(const std::string& name) {
    const std::pair<const char*, ZarrType> names[] = {
        {"uint8", {'u', 1}},  {"int8", {'i', 1}},  {"uint16", {'u', 2}},  {"int16", {'i', 2}},
        {"uint32", {'u', 4}}, {"int32", {'i', 4}}, {"float32", {'f', 4}}, {"float64", {'f', 8}}};
    for (const auto& [n, type] : names)
        if (name == n) return type;
    return std::nullopt;
}

/// The fill value: a number, "NaN", "Infinity", "-Infinity", null (0), or for v3 floats the
/// bits as "0x..." hex. Integer types need a whole number in their range.
double parseFill(const std::string& path, const json& node, ZarrType type) {
    double fill = 0.0;
    if (node.is_number()) {
        fill = node.get<double>();
    } else if (node.is_string()) {
        const std::string s = node.get<std::string>();
        if (s == "NaN")
            fill = std::numeric_limits<double>::quiet_NaN();
        else if (s == "Infinity")
            fill = std::numeric_limits<double>::infinity();
        else if (s == "-Infinity")
            fill = -std::numeric_limits<double>::infinity();
        else if (s.starts_with("0x") && type.kind == 'f' &&
                 s.size() == 2 + 2 * size_t(type.bytes)) {
            uint64_t bits = 0;
            const auto [end, error] = std::from_chars(s.data() + 2, s.data() + s.size(), bits, 16);
            if (error != std::errc() || end != s.data() + s.size())
                throw IoError(path, "fill_value " + quoted(node) + " is not a number");
            fill = type.bytes == 4 ? double(std::bit_cast<float>(uint32_t(bits)))
                                   : std::bit_cast<double>(bits);
        } else
            throw IoError(path, "fill_value " + quoted(node) + " is not a number");
    } else if (!node.is_null()) {
        throw IoError(path, "fill_value " + quoted(node) + " is not a number");
    }
    if (type.kind != 'f') {
        withTypes(type, [&](auto stored, auto) {
            using T = decltype(stored);
            if (!(fill >= double(std::numeric_limits<T>::min()) &&
                  fill <= double(std::numeric_limits<T>::max()) && fill == std::floor(fill)))
                throw IoError(
                    path, "fill_value " + quoted(node) + " is not a " + typeName(type) + " value");
        });
    }
    return fill;
}

/// Throws IoError unless a chunk of array.chunks (`chunks` in the file) fits kMaxChunkBytes.
void checkChunkBytes(const ZarrArray& array, const json& chunks, const char* chunkName) {
    uint64_t bytes = uint64_t(array.type.bytes);
    for (int64_t size : array.chunks)
        if (__builtin_mul_overflow(bytes, uint64_t(size), &bytes) || bytes > kMaxChunkBytes)
            throw IoError(array.metaPath, std::string(chunkName) + " " + quoted(chunks) + " of " +
                                              typeName(array.type) + ": chunks of more than " +
                                              std::to_string(kMaxChunkBytes >> 20) +
                                              " MiB are not supported");
}

/// Shape and chunk shape: 3 to 5 dimensions of sizes in [1, 2^31 - 1), and (where
/// `checkBytes`) a chunk whose bytes fit kMaxChunkBytes.
void checkShape(ZarrArray& array, const json& shape, const json& chunks, const char* chunkName,
                bool checkBytes = true) {
    const std::string& path = array.metaPath;
    array.shape = wholeNumbers(path, shape, "shape", 0, kMaxAxis);
    const size_t n = array.shape.size();
    if (n < 3 || n > 5)
        throw IoError(path, "shape " + quoted(shape) + " has " + std::to_string(n) +
                                " dimensions: brickray reads 3 to 5 (t, c, z, y, x)");
    for (int64_t size : array.shape)
        if (size < 1) throw IoError(path, "shape " + quoted(shape) + " has an empty dimension");
    array.chunks = wholeNumbers(path, chunks, chunkName, 1, kMaxAxis, n);
    if (checkBytes) checkChunkBytes(array, chunks, chunkName);
    array.storedOrder.resize(n);
    for (size_t i = 0; i < n; ++i) array.storedOrder[i] = int(i);
}

/// The "codecs" of a v3 array: transpose, then bytes (the byte order), then at most one
/// compressor and a crc32c.
void readV3Codecs(ZarrArray& array, const json& codecs) {
    const std::string& path = array.metaPath;
    if (!codecs.is_array()) throw IoError(path, "codecs " + quoted(codecs) + " is not an array");
    bool bytes = false;
    for (const json& codec : codecs) {
        const std::string name = text(path, member(path, codec, "name", "a codec"), "codec name");
        const json* config = optionalMember(codec, "configuration");
        if (name == "transpose" && !bytes) {
            const std::vector<int64_t> order = wholeNumbers(
                path, config ? member(path, *config, "order", "transpose") : json(),
                "transpose order", 0, int64_t(array.shape.size()) - 1, array.shape.size());
            std::vector<int> composed(order.size());
            std::vector<bool> seen(order.size(), false);
            for (size_t i = 0; i < order.size(); ++i) {
                if (seen[size_t(order[i])])
                    throw IoError(path,
                                  "transpose order " + quoted(*config) + " is not a permutation");
                seen[size_t(order[i])] = true;
                composed[i] = array.storedOrder[size_t(order[i])];
            }
            array.storedOrder = composed;
        } else if (name == "bytes" && !bytes) {
            bytes = true;
            const json* endian = config ? optionalMember(*config, "endian") : nullptr;
            const std::string e = endian ? text(path, *endian, "endian") : "little";
            if (e != "little" && e != "big")
                throw IoError(path, "bytes endian '" + printable(e) + "': expected little or big");
            array.type.bigEndian = e == "big";
        } else if (name == "crc32c" && bytes && !array.crc32c) {
            array.crc32c = true;
        } else if (std::optional<Compressor> c = zarr::compressorNamed(name);
                   c && bytes && !array.crc32c && array.compressor == Compressor::None) {
            array.compressor = *c;
        } else {
            throw IoError(path, "codec '" + printable(name) +
                                    "' is not supported here (brickray reads transpose, bytes, "
                                    "one of blosc, gzip, zstd, and crc32c, in that order)");
        }
    }
    if (!bytes) throw IoError(path, "codecs " + quoted(codecs) + " have no bytes codec");
}

/// A sharding_indexed codec's configuration: array.chunks (the grid's, a shard's shape) become
/// shardShape, its inner chunk_shape the chunks, its codecs theirs; the index must be little
/// endian bytes, with or without a crc32c.
void readSharding(ZarrArray& array, const json& config) {
    const std::string& path = array.metaPath;
    array.shardShape = array.chunks;
    const json& inner = member(path, config, "chunk_shape", "sharding_indexed");
    array.chunks =
        wholeNumbers(path, inner, "sharding chunk_shape", 1, kMaxAxis, array.shape.size());
    checkChunkBytes(array, inner, "sharding chunk_shape");
    uint64_t perShard = 1;
    for (size_t d = 0; d < array.chunks.size(); ++d) {
        if (array.shardShape[d] % array.chunks[d] != 0)
            throw IoError(path, "sharding chunk_shape " + quoted(inner) +
                                    " does not divide the shard's chunk_shape");
        perShard *= uint64_t(array.shardShape[d] / array.chunks[d]);
        if (perShard > kMaxShardChunks)
            throw IoError(path, "shards of more than " + std::to_string(kMaxShardChunks) +
                                    " chunks are not supported");
    }
    readV3Codecs(array, member(path, config, "codecs", "sharding_indexed"));
    if (const json* location = optionalMember(config, "index_location")) {
        const std::string where = text(path, *location, "index_location");
        if (where != "start" && where != "end")
            throw IoError(path, "index_location '" + printable(where) + "': expected start or end");
        array.indexAtEnd = where == "end";
    }
    const json* index = optionalMember(config, "index_codecs");
    const auto named = [](const json& codec, const char* name) {
        return codec.is_object() && codec.value("name", json()) == name;
    };
    const json* bytes = index && index->is_array() && !index->empty() ? &(*index)[0] : nullptr;
    const json* bytesConfig = bytes ? optionalMember(*bytes, "configuration") : nullptr;
    const json* endian = bytesConfig ? optionalMember(*bytesConfig, "endian") : nullptr;
    const bool little = bytes && named(*bytes, "bytes") && (!endian || *endian == "little");
    array.indexCrc32c = little && index->size() == 2 && named((*index)[1], "crc32c");
    if (!little || index->size() > 2 || (index->size() == 2 && !array.indexCrc32c))
        throw IoError(path, "index_codecs " + (index ? quoted(*index) : std::string("missing")) +
                                ": brickray reads little-endian bytes, then a crc32c or not");
}

}  // namespace

/// Member `key` of the object `node`, or an IoError saying that `where` lacks it.
const json& member(const std::string& path, const json& node, const char* key,
                   const std::string& where) {
    if (!node.is_object() || !node.contains(key))
        throw IoError(path, where + " has no \"" + key + "\"");
    return node[key];
}

/// Member `key` of `node`, nullptr where it is absent or null.
const json* optionalMember(const json& node, const char* key) {
    if (!node.is_object()) return nullptr;
    auto it = node.find(key);
    return it == node.end() || it->is_null() ? nullptr : &*it;
}

std::string quoted(const json& node) {
    return printable(node.dump());
}

std::string text(const std::string& path, const json& node, const std::string& what) {
    if (!node.is_string()) throw IoError(path, what + " is " + quoted(node) + ": not a string");
    return node.get<std::string>();
}

/// An array of whole numbers in [low, high], of `count` entries where count > 0.
std::vector<int64_t> wholeNumbers(const std::string& path, const json& node,
                                  const std::string& what, int64_t low, int64_t high,
                                  size_t count) {
    if (!node.is_array() || (count > 0 && node.size() != count))
        throw IoError(path, what + " is " + quoted(node) + ": expected an array of " +
                                (count > 0 ? std::to_string(count) + " " : "") + "whole numbers");
    std::vector<int64_t> values;
    for (const json& entry : node) values.push_back(wholeNumber(path, entry, what, low, high));
    return values;
}

/// An array of `count` finite numbers.
std::vector<double> realNumbers(const std::string& path, const json& node, const std::string& what,
                                size_t count) {
    if (!node.is_array() || node.size() != count)
        throw IoError(path, what + " is " + quoted(node) + ": expected an array of " +
                                std::to_string(count) + " numbers");
    std::vector<double> values;
    for (const json& entry : node) {
        if (!entry.is_number() || !std::isfinite(entry.get<double>()))
            throw IoError(path, what + " is " + quoted(node) + ": expected finite numbers");
        values.push_back(entry.get<double>());
    }
    return values;
}

json readObject(const std::string& path, const char* what) {
    json node = readJsonFile(path, what);
    if (!node.is_object()) throw IoError(path, std::string(what) + " is not a JSON object");
    return node;
}

/// brickray's name of a stored type ("u8" ... "f64").
std::string typeName(ZarrType type) {
    return type.kind + std::to_string(type.bytes * 8);
}

/// The VoxelType a stored type is delivered as: exact where one holds every value, else f32.
VoxelType deliveredType(ZarrType type) {
    if (type.kind == 'u' && type.bytes == 1) return VoxelType::U8;
    if (type.kind == 'u' && type.bytes == 2) return VoxelType::U16;
    if (type.kind == 'i' && type.bytes <= 2) return VoxelType::I16;
    return VoxelType::F32;
}

/// The nominal value range of a stored type (the bricker measures the real one).
void setNominalRange(VolumeDesc& desc, ZarrType type) {
    desc.valueMin = 0.0, desc.valueMax = 1.0;
    if (type.kind == 'f') return;
    const double bits = 8.0 * type.bytes;
    desc.valueMax = type.kind == 'u' ? std::exp2(bits) - 1.0 : std::exp2(bits - 1.0) - 1.0;
    desc.valueMin = type.kind == 'u' ? 0.0 : -std::exp2(bits - 1.0);
}

/// The .zarray of the array in `folder` (Zarr v2).
ZarrArray readZarray(const std::string& folder) {
    ZarrArray array;
    array.folder = folder;
    array.metaPath = (fs::path(folder) / ".zarray").string();
    const std::string& path = array.metaPath;
    const json meta = readObject(path, "Zarr array metadata (.zarray)");
    if (wholeNumber(path, member(path, meta, "zarr_format", ".zarray"), "zarr_format", 0, 99) != 2)
        throw IoError(path, "zarr_format " + quoted(meta["zarr_format"]) + ": expected 2");
    const json& dtype = member(path, meta, "dtype", ".zarray");
    if (!dtype.is_string())
        throw IoError(path, "dtype " + quoted(dtype) + ": structured types are not supported");
    std::optional<ZarrType> type = parseV2Dtype(dtype.get<std::string>());
    if (!type)
        throw IoError(path, "dtype " + quoted(dtype) +
                                " is not supported (u1, i1, u2, i2, u4, i4, f4, f8 of either "
                                "byte order)");
    array.type = *type;
    checkShape(array, member(path, meta, "shape", ".zarray"),
               member(path, meta, "chunks", ".zarray"), "chunks");
    const std::string order = text(path, member(path, meta, "order", ".zarray"), "order");
    if (order != "C" && order != "F")
        throw IoError(path, "order '" + printable(order) + "': expected C or F");
    if (order == "F") std::reverse(array.storedOrder.begin(), array.storedOrder.end());
    if (const json* separator = optionalMember(meta, "dimension_separator")) {
        const std::string s = text(path, *separator, "dimension_separator");
        if (s != "." && s != "/")
            throw IoError(path, "dimension_separator '" + printable(s) + "': expected . or /");
        array.separator = s[0];
    }
    array.fill = parseFill(path, meta.value("fill_value", json()), array.type);
    if (const json* compressor = optionalMember(meta, "compressor")) {
        const std::string id = text(path, member(path, *compressor, "id", "compressor"), "id");
        std::optional<Compressor> known = zarr::compressorNamed(id);
        if (!known)
            throw IoError(path, "compressor '" + printable(id) +
                                    "' is not supported (blosc, zlib, gzip, zstd, lz4 or null)");
        array.compressor = *known;
    }
    if (const json* filters = optionalMember(meta, "filters"); filters && !filters->empty())
        throw IoError(path, "filters " + quoted(*filters) + " are not supported");
    return array;
}

/// The zarr.json `meta` of the array in `folder` (Zarr v3).
ZarrArray readV3Array(const std::string& folder, const std::string& path, const json& meta) {
    ZarrArray array;
    array.folder = folder;
    array.metaPath = path;
    array.version = 3;
    const std::string dataType =
        text(path, member(path, meta, "data_type", "zarr.json"), "data_type");
    std::optional<ZarrType> type = parseV3Type(dataType);
    if (!type)
        throw IoError(path, "data_type '" + printable(dataType) +
                                "' is not supported (uint8, int8, uint16, int16, uint32, int32, "
                                "float32, float64)");
    array.type = *type;
    const json& grid = member(path, meta, "chunk_grid", "zarr.json");
    if (text(path, member(path, grid, "name", "chunk_grid"), "chunk_grid name") != "regular")
        throw IoError(path, "chunk_grid " + quoted(grid) + ": only regular grids are supported");
    const json& codecs = member(path, meta, "codecs", "zarr.json");
    const bool sharded = codecs.is_array() && codecs.size() == 1 && codecs[0].is_object() &&
                         codecs[0].value("name", json()) == "sharding_indexed";
    checkShape(array, member(path, meta, "shape", "zarr.json"),
               member(path, member(path, grid, "configuration", "chunk_grid"), "chunk_shape",
                      "chunk_grid configuration"),
               "chunk_shape", !sharded);
    array.keyPrefix = "c/";
    array.separator = '/';
    if (const json* encoding = optionalMember(meta, "chunk_key_encoding")) {
        const std::string name =
            text(path, member(path, *encoding, "name", "chunk_key_encoding"), "encoding name");
        if (name != "default" && name != "v2")
            throw IoError(path,
                          "chunk_key_encoding '" + printable(name) + "': expected default or v2");
        const json* config = optionalMember(*encoding, "configuration");
        const json* separator = config ? optionalMember(*config, "separator") : nullptr;
        const std::string s =
            separator ? text(path, *separator, "separator") : (name == "v2" ? "." : "/");
        if (s != "." && s != "/")
            throw IoError(path, "chunk key separator '" + printable(s) + "': expected . or /");
        array.separator = s[0];
        array.keyPrefix = name == "v2" ? "" : "c" + s;
    }
    array.fill = parseFill(path, meta.value("fill_value", json()), array.type);
    if (sharded)
        readSharding(array, member(path, codecs[0], "configuration", "sharding_indexed"));
    else
        readV3Codecs(array, codecs);
    if (const json* names = optionalMember(meta, "dimension_names"); names && names->is_array())
        for (const json& name : *names)
            array.dimensionNames.push_back(name.is_string() ? name.get<std::string>() : "");
    return array;
}

/// The array in `folder`, of Zarr `version` 2 (its .zarray) or 3 (its zarr.json).
ZarrArray readArray(const std::string& folder, int version) {
    if (version == 2) return readZarray(folder);
    const std::string path = (fs::path(folder) / "zarr.json").string();
    const json meta = readObject(path, "Zarr array metadata (zarr.json)");
    if (meta.value("node_type", json()) != "array")
        throw IoError(
            path, "node_type " + quoted(meta.value("node_type", json())) + ": expected an array");
    return readV3Array(folder, path, meta);
}

}  // namespace brickray::readers::zarr
