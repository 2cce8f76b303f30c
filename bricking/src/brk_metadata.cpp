#include "brk_metadata.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include <brickray/core/error.h>

namespace brickray::brk {
namespace {

using nlohmann::json;

json vec3(glm::dvec3 v) {
    return json::array({v.x, v.y, v.z});
}
json ivec3(glm::ivec3 v) {
    return json::array({v.x, v.y, v.z});
}

json levelToJson(const BrkLevelInfo& level) {
    return {{"dims", ivec3(level.dims)},
            {"data_bricks", level.dataBricks},
            {"constant_bricks", level.constantBricks},
            {"empty_bricks", level.emptyBricks},
            {"stored_bytes", level.storedBytes}};
}

template <typename T>
T get(const json& j, const char* key, const std::string& path) {
    try {
        return j.at(key).get<T>();
    } catch (const json::exception& e) {
        throw IoError(path,
                      std::string("metadata: bad or missing '") + key + "' (" + e.what() + ")");
    }
}

glm::dvec3 getVec3(const json& j, const char* key, const std::string& path) {
    auto v = get<std::vector<double>>(j, key, path);
    if (v.size() != 3) throw IoError(path, std::string("metadata: '") + key + "' needs 3 values");
    return {v[0], v[1], v[2]};
}

/// "direction": the world directions of the index axes x, y, z, three unit vectors; absent
/// (files before it, and axis-aligned volumes) is the identity.
glm::dmat3 getDirection(const json& j, const std::string& path) {
    if (!j.contains("direction")) return glm::dmat3(1.0);
    auto v = get<std::vector<std::vector<double>>>(j, "direction", path);
    glm::dmat3 d;
    bool ok = v.size() == 3;
    for (size_t a = 0; ok && a < 3; ++a) {
        ok = v[a].size() == 3;
        if (ok) d[int(a)] = {v[a][0], v[a][1], v[a][2]};
    }
    // Orthonormal (a reflection allowed): the renderers turn the camera by its transpose.
    glm::dmat3 e = glm::transpose(d) * d;
    for (int a = 0; ok && a < 3; ++a)
        for (int b = 0; b < 3; ++b) ok = ok && std::abs(e[a][b] - (a == b ? 1.0 : 0.0)) < 1e-6;
    if (!ok) throw IoError(path, "metadata: 'direction' is not three orthonormal 3-vectors");
    return d;
}

glm::ivec3 getIVec3(const json& j, const char* key, const std::string& path) {
    auto v = get<std::vector<int>>(j, key, path);
    if (v.size() != 3) throw IoError(path, std::string("metadata: '") + key + "' needs 3 values");
    return {v[0], v[1], v[2]};
}

template <typename Enum, typename Parse>
Enum getEnum(const json& j, const char* key, const std::string& path, Parse parse) {
    std::string name = get<std::string>(j, key, path);
    try {
        return parse(name);
    } catch (const InputError& e) {  // e quotes the file's text: capped
        throw IoError(
            path, std::string("metadata: '") + key + "': " + printable(e.what(), 2 * kQuotedChars));
    }
}

BrkLevelInfo levelFromJson(const json& j, const std::string& path) {
    BrkLevelInfo level;
    level.dims = getIVec3(j, "dims", path);
    level.dataBricks = get<uint64_t>(j, "data_bricks", path);
    level.constantBricks = get<uint64_t>(j, "constant_bricks", path);
    level.emptyBricks = get<uint64_t>(j, "empty_bricks", path);
    level.storedBytes = get<uint64_t>(j, "stored_bytes", path);
    return level;
}

}  // namespace

std::string_view codecName(Codec codec) {
    switch (codec) {
        case Codec::None:
            return "none";
        case Codec::Lz4:
            return "lz4";
        case Codec::Zstd:
            return "zstd";
    }
    return "?";
}

Codec parseCodec(std::string_view name) {
    for (Codec c : {Codec::None, Codec::Lz4, Codec::Zstd})
        if (codecName(c) == name) return c;
    throw InputError("unknown codec '" + std::string(name) + "' (expected none, lz4 or zstd)");
}

std::string_view lodFilterName(LodFilter filter) {
    return filter == LodFilter::Max ? "max" : "mean";
}

LodFilter parseLodFilter(std::string_view name) {
    if (name == "max") return LodFilter::Max;
    if (name == "mean") return LodFilter::Mean;
    throw InputError("unknown LOD filter '" + std::string(name) + "' (expected max or mean)");
}

std::string metadataToJson(const BrkMetadata& m) {
    json levels = json::array();
    for (const BrkLevelInfo& level : m.levels) levels.push_back(levelToJson(level));
    json j = {{"format", "brickray"},
              {"version", kVersion},
              {"writer", m.writer},
              {"dims", ivec3(m.desc.dims)},
              {"spacing", vec3(m.desc.spacing)},
              {"origin", vec3(m.desc.origin)},
              {"direction", json::array({vec3(m.desc.direction[0]), vec3(m.desc.direction[1]),
                                         vec3(m.desc.direction[2])})},
              {"type", std::string(voxelTypeName(m.desc.type))},
              {"value_range", json::array({m.desc.valueMin, m.desc.valueMax})},
              {"source", m.desc.source},
              {"brick_size", m.brickSize},
              {"apron", m.apron},
              {"region_size", m.regionSize},
              {"codec", std::string(codecName(m.codec))},
              {"codec_level", m.codecLevel},
              {"lod_filter", std::string(lodFilterName(m.lodFilter))},
              {"sparse", m.sparse},
              {"background", m.background},
              {"level_set", m.levelSet},
              {"payload_alignment", m.payloadAlignment},
              {"levels", levels},
              {"histogram",
               {{"range", json::array({m.histogram.min, m.histogram.max})},
                {"counts", m.histogram.counts}}}};
    return j.dump(1);
}

BrkMetadata metadataFromJson(const std::string& text, const std::string& path) {
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw IoError(path, "metadata is not a JSON object");
    if (get<std::string>(j, "format", path) != "brickray")
        throw IoError(path, "metadata: 'format' is not \"brickray\"");
    BrkMetadata m;
    m.writer = j.value("writer", "");
    m.desc.dims = getIVec3(j, "dims", path);
    m.desc.spacing = getVec3(j, "spacing", path);
    m.desc.origin = getVec3(j, "origin", path);
    m.desc.direction = getDirection(j, path);
    m.desc.type = getEnum<VoxelType>(j, "type", path, parseVoxelType);
    auto range = get<std::vector<double>>(j, "value_range", path);
    if (range.size() != 2) throw IoError(path, "metadata: 'value_range' needs 2 values");
    m.desc.valueMin = range[0], m.desc.valueMax = range[1];
    m.desc.source = get<std::string>(j, "source", path);
    m.brickSize = get<int>(j, "brick_size", path);
    m.apron = get<int>(j, "apron", path);
    m.regionSize = get<int>(j, "region_size", path);
    m.codec = getEnum<Codec>(j, "codec", path, parseCodec);
    m.codecLevel = get<int>(j, "codec_level", path);
    m.lodFilter = getEnum<LodFilter>(j, "lod_filter", path, parseLodFilter);
    m.sparse = get<bool>(j, "sparse", path);
    m.background = get<double>(j, "background", path);
    m.levelSet = get<bool>(j, "level_set", path);
    m.payloadAlignment = get<uint32_t>(j, "payload_alignment", path);
    for (const json& level : get<json>(j, "levels", path))
        m.levels.push_back(levelFromJson(level, path));
    json histogram = get<json>(j, "histogram", path);
    auto hrange = get<std::vector<double>>(histogram, "range", path);
    if (hrange.size() != 2) throw IoError(path, "metadata: histogram 'range' needs 2 values");
    m.histogram.min = hrange[0], m.histogram.max = hrange[1];
    m.histogram.counts = get<std::vector<uint64_t>>(histogram, "counts", path);
    return m;
}

}  // namespace brickray::brk
