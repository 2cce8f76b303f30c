/// @file zarr.cpp
/// Zarr stores on a local file system: OME-Zarr 0.4 (Zarr v2: .zattrs + .zarray), OME-Zarr 0.5
/// (Zarr v3: zarr.json), and plain arrays of either version.
///
/// An OME-Zarr image is a multiscale group: its "datasets" are the levels (--level, 0 the
/// finest), each an array of 3 to 5 dimensions named by "axes" (t, c, z, y, x); brickray reads
/// time point 0, the channel --channel picks, and the three space axes as X = x, Y = y, Z = z.
/// The level's coordinate transformations (its own, then the multiscale's) give spacing and
/// the world position of the centre of voxel (0,0,0), as for every other reader.
///
/// Memory is one layer of chunks across the plane, decoded to the delivered type and cropped to
/// the volume (the chunks' planes; for banded bricking, only the chunk rows the band touches),
/// plus one chunk's encoded and decoded bytes: a slab reads exactly the chunks its planes
/// touch, each once when planes come in z order. A chunk file that does not exist is the fill
/// value, written without touching the disk, so the bricker makes it one Constant brick; an
/// edge chunk is stored whole and cropped here. Every size the metadata gives is checked
/// against overflow, and a chunk against its encoded and decoded size (zarr_codecs.h), before
/// anything is allocated by it.
#include "zarr_reader.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <filesystem>
#include <optional>

#include <unistd.h>

#include <brickray/core/error.h>

#include "reader_util.h"
#include "zarr_codecs.h"
#include "zarr_metadata.h"

namespace brickray::readers {
namespace {

namespace fs = std::filesystem;
using namespace zarr;  // the reader's own helpers: zarr_metadata.h, zarr_codecs.h

/// Calls `f(D())` with D the C++ type of a delivered VoxelType.
template <typename F>
void withDelivered(VoxelType type, F&& f) {
    switch (type) {
        case VoxelType::U8:
            return f(uint8_t());
        case VoxelType::U16:
            return f(uint16_t());
        case VoxelType::I16:
            return f(int16_t());
        case VoxelType::F32:
            return f(float());
    }
}

// ---- axes ----------------------------------------------------------------------------------

/// Which of the array's dimensions is time, channel, x, y and z (-1: absent), and the units
/// of the space axes.
struct AxisRoles {
    int time = -1, channel = -1;
    std::array<int, 3> space{-1, -1, -1};  ///< x, y, z
    std::string unit;                      ///< "micrometer", or "" where none is given
};

/// Without names: t, c, z, y, x from the end (3D: z, y, x; 4D: c, z, y, x).
AxisRoles defaultRoles(size_t dims) {
    AxisRoles roles;
    const int n = int(dims);
    roles.space = {n - 1, n - 2, n - 3};
    if (n >= 4) roles.channel = n - 4;
    if (n == 5) roles.time = 0;
    return roles;
}

/// The roles of named axes: OME "axes" (names, or objects with name, type and unit) or v3
/// dimension_names; a time axis, a channel axis and three space axes, the space axes by their
/// names x, y, z where they have them, else in the order z, y, x.
AxisRoles namedRoles(const std::string& path, const json& axes, size_t dims) {
    if (!axes.is_array() || axes.size() != dims)
        throw IoError(path, "axes " + quoted(axes) + ": expected " + std::to_string(dims) +
                                " axes, one per dimension of the array");
    AxisRoles roles;
    std::vector<int> space;
    std::vector<std::string> spaceNames, units;
    for (size_t i = 0; i < dims; ++i) {
        const json& axis = axes[i];
        const std::string name =
            axis.is_object() ? text(path, member(path, axis, "name", "an axis"), "axis name")
                             : text(path, axis, "axis");
        const json* typeNode = optionalMember(axis, "type");
        const std::string type = typeNode ? text(path, *typeNode, "axis type") : "";
        const bool untypedSpace = type.empty() && (name == "x" || name == "y" || name == "z");
        int* slot = nullptr;
        if (type == "time" || (type.empty() && name == "t")) slot = &roles.time;
        if (type == "channel" || (type.empty() && name == "c")) slot = &roles.channel;
        if (slot && *slot >= 0)
            throw IoError(path, "axes " + quoted(axes) + " have two axes of type " +
                                    (type.empty() ? name : type));
        if (slot) {
            *slot = int(i);
            continue;
        }
        if (type != "space" && !untypedSpace)
            throw IoError(path, "axis '" + printable(name) + "' of type '" + printable(type) +
                                    "': brickray reads time, channel and space axes");
        space.push_back(int(i));
        spaceNames.push_back(name);
        const json* unit = optionalMember(axis, "unit");
        units.push_back(unit && unit->is_string() ? unit->get<std::string>() : "");
    }
    if (space.size() != 3)
        throw IoError(path, "axes " + quoted(axes) + " have " + std::to_string(space.size()) +
                                " space axes: a volume needs 3");
    std::vector<std::string> sorted = spaceNames;
    std::sort(sorted.begin(), sorted.end());
    const bool named = sorted == std::vector<std::string>{"x", "y", "z"};
    for (size_t a = 0; a < 3; ++a) {
        size_t k = 2 - a;  // z, y, x in order
        if (named)
            k = size_t(std::find(spaceNames.begin(), spaceNames.end(), std::string(1, "xyz"[a])) -
                       spaceNames.begin());
        roles.space[a] = space[k];
    }
    if (units[0] == units[1] && units[1] == units[2]) roles.unit = units[0];
    return roles;
}

// ---- the source ----------------------------------------------------------------------------

/// A Zarr array read a layer of chunks at a time.
class ZarrSource final : public VolumeSource {
  public:
    ZarrSource(ZarrArray array, const AxisRoles& roles, int channel, int channels, VolumeDesc desc)
        : array_(std::move(array)),
          roles_(roles),
          channel_(channel),
          channels_(channels),
          desc_(std::move(desc)) {
        const size_t n = array_.shape.size();
        strides_.assign(n, 1);
        for (size_t i = n - 1; i-- > 0;) {
            const size_t inner = size_t(array_.storedOrder[i + 1]);
            strides_[size_t(array_.storedOrder[i])] =
                strides_[inner] * size_t(array_.chunks[inner]);
        }
        chunkBytes_ = size_t(array_.type.bytes);
        for (int64_t size : array_.chunks) chunkBytes_ *= size_t(size);
        // Any of the compressors' worst cases (incompressible data) is well within this.
        maxFileBytes_ = array_.compressor == Compressor::None
                            ? chunkBytes_
                            : chunkBytes_ + chunkBytes_ / 8 + 4096;
        if (array_.crc32c) maxFileBytes_ += 4;
        voxelBytes_ = voxelTypeSize(desc_.type);
    }
    VolumeDesc desc() const override { return desc_; }
    int channels() const override { return channels_; }

    void readSlab(int z0, int count, float* values, uint8_t* /*active*/) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        const size_t plane = size_t(desc_.dims.x) * size_t(desc_.dims.y);
        for (int i = 0; i < count; ++i) {
            const uint8_t* voxels = layerRows(z0 + i, 0, desc_.dims.y);
            withDelivered(desc_.type, [&](auto delivered) {
                using D = decltype(delivered);
                const D* from = reinterpret_cast<const D*>(voxels);
                std::transform(from, from + plane, values + size_t(i) * plane,
                               [](D v) { return float(v); });
            });
        }
    }
    bool readStoredSlab(int z0, int count, void* voxels) override {
        return readStoredRows(z0, count, 0, desc_.dims.y, voxels);
    }
    bool readStoredRows(int z0, int count, int y0, int y1, void* voxels) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        BR_CHECK(y0 >= 0 && y0 <= y1 && y1 <= desc_.dims.y);
        const size_t band = size_t(y1 - y0) * size_t(desc_.dims.x) * voxelBytes_;
        for (int i = 0; i < count && band > 0; ++i)
            std::memcpy(static_cast<uint8_t*>(voxels) + size_t(i) * band, layerRows(z0 + i, y0, y1),
                        band);
        return true;
    }

  private:
    int axis(int a) const { return roles_.space[size_t(a)]; }
    int64_t chunkEdge(int a) const { return array_.chunks[size_t(axis(a))]; }

    /// Rows [y0, y1) of plane z, decoded: the layer of chunks holding them, loaded if it is
    /// not the one held.
    const uint8_t* layerRows(int z, int y0, int y1) {
        const int64_t cz = chunkEdge(2), cy = chunkEdge(1);
        const int64_t layer = z / cz, first = y0 / cy, end = (y1 + cy - 1) / cy;
        if (layer != layer_ || first < firstRow_ || end > endRow_) loadLayer(layer, first, end);
        const int64_t rowBegin = firstRow_ * cy;
        const int64_t rows = std::min<int64_t>(endRow_ * cy, desc_.dims.y) - rowBegin;
        const size_t offset = ((size_t(z - layer * cz) * size_t(rows) + size_t(y0 - rowBegin)) *
                               size_t(desc_.dims.x));
        return layer_bytes_.data() + offset * voxelBytes_;
    }

    /// Decodes chunk rows [first, end) of chunk layer `layer` into layer_bytes_.
    void loadLayer(int64_t layer, int64_t first, int64_t end) {
        const int64_t cz = chunkEdge(2), cy = chunkEdge(1), cx = chunkEdge(0);
        const int64_t planes = std::min<int64_t>(cz, desc_.dims.z - layer * cz);
        const int64_t rowBegin = first * cy;
        const int64_t rows = std::min<int64_t>(end * cy, desc_.dims.y) - rowBegin;
        uint64_t bytes = uint64_t(voxelBytes_);
        const uint64_t memory = uint64_t(sysconf(_SC_PHYS_PAGES)) * uint64_t(sysconf(_SC_PAGESIZE));
        for (int64_t factor : {planes, rows, int64_t(desc_.dims.x)})
            if (__builtin_mul_overflow(bytes, uint64_t(factor), &bytes) || bytes > memory)
                throw IoError(array_.metaPath,
                              "chunks of " + std::to_string(cz) + " planes: a layer of them " +
                                  "across the volume is more bytes than this machine's memory");
        layer_ = -1;
        layer_bytes_.resize(size_t(bytes));
        for (int64_t ky = first; ky < end; ++ky)
            for (int64_t kx = 0; kx * cx < desc_.dims.x; ++kx)
                loadChunk(layer, ky, kx, rowBegin, rows);
        layer_ = layer, firstRow_ = first, endRow_ = end;
    }

    /// The path of the chunk of grid coordinates `index`.
    std::string chunkPath(const std::vector<int64_t>& index) const {
        std::string key = array_.keyPrefix;
        for (size_t i = 0; i < index.size(); ++i)
            key += (i ? std::string(1, array_.separator) : "") + std::to_string(index[i]);
        return (fs::path(array_.folder) / key).string();
    }

    /// Chunk (layer, ky, kx) of time point 0 and the channel, cropped into the layer whose
    /// rows start at rowBegin.
    void loadChunk(int64_t layer, int64_t ky, int64_t kx, int64_t rowBegin, int64_t rows) {
        std::vector<int64_t> index(array_.shape.size(), 0);
        size_t base = 0;
        if (roles_.channel >= 0) {
            const int64_t cc = array_.chunks[size_t(roles_.channel)];
            index[size_t(roles_.channel)] = channel_ / cc;
            base = size_t(channel_ % cc) * strides_[size_t(roles_.channel)];
        }
        const int64_t k[3] = {kx, ky, layer};
        int64_t count[3];
        for (int a = 0; a < 3; ++a) {
            index[size_t(axis(a))] = k[a];
            count[a] = std::min<int64_t>(chunkEdge(a), desc_.dims[a] - k[a] * chunkEdge(a));
        }
        const size_t rowStride = size_t(desc_.dims.x), planeStride = size_t(rows) * rowStride;
        const size_t outBase =
            size_t(ky * chunkEdge(1) - rowBegin) * rowStride + size_t(kx * chunkEdge(0));
        std::string path;
        const bool present = readChunk(index, path);
        if (present) decode(path);
        withTypes(array_.type, [&](auto stored, auto delivered) {
            using T = decltype(stored);
            using D = decltype(delivered);
            D* out = reinterpret_cast<D*>(layer_bytes_.data()) + outBase;
            const D fill = D(T(array_.fill));
            const size_t sx = strides_[size_t(axis(0))], sy = strides_[size_t(axis(1))],
                         sz = strides_[size_t(axis(2))];
            for (int64_t z = 0; z < count[2]; ++z)
                for (int64_t y = 0; y < count[1]; ++y) {
                    D* row = out + size_t(z) * planeStride + size_t(y) * rowStride;
                    if (!present) {
                        std::fill(row, row + count[0], fill);
                        continue;
                    }
                    const uint8_t* from =
                        chunk_.data() + (base + size_t(z) * sz + size_t(y) * sy) * sizeof(T);
                    for (int64_t x = 0; x < count[0]; ++x) {
                        T value;
                        std::memcpy(&value, from + size_t(x) * sx * sizeof(T), sizeof(T));
                        row[x] = D(value);
                    }
                }
        });
    }

    /// The encoded bytes of the chunk of grid coordinates `index` into file_, false where it
    /// is absent; `path` names it (a shard and the chunk's entry in it).
    bool readChunk(const std::vector<int64_t>& index, std::string& path) {
        if (array_.shardShape.empty()) {
            path = chunkPath(index);
            return zarr::readChunkFile(path, maxFileBytes_, file_);
        }
        std::vector<int64_t> shard(index.size());
        size_t entry = 0, chunks = 1;
        for (size_t d = 0; d < index.size(); ++d) {
            const int64_t perShard = array_.shardShape[d] / array_.chunks[d];
            shard[d] = index[d] / perShard;
            entry = entry * size_t(perShard) + size_t(index[d] % perShard);
            chunks *= size_t(perShard);
        }
        path = chunkPath(shard);
        const bool present = shards_.read(path, chunks, array_.indexAtEnd, array_.indexCrc32c,
                                          entry, maxFileBytes_, file_);
        path += " (chunk " + std::to_string(entry) + " of the shard)";
        return present;
    }

    /// file_ (a chunk file's bytes) into chunk_ in native byte order, checked against its CRC
    /// where it has one.
    void decode(const std::string& path) {
        size_t size = file_.size();
        if (array_.crc32c) {
            if (size < 4) throw IoError(path, "chunk too short for its crc32c");
            size -= 4;
            uint32_t stored = 0;
            for (int i = 0; i < 4; ++i) stored |= uint32_t(file_[size + size_t(i)]) << (8 * i);
            if (zarr::crc32c(file_.data(), size) != stored)
                throw IoError(path, "chunk fails its crc32c checksum");
        }
        zarr::decodeChunk(path, array_.compressor, file_.data(), size, chunk_, chunkBytes_);
        // Into the machine's byte order once, so that cropping copies plain values.
        const size_t each = size_t(array_.type.bytes);
        if (each > 1 && array_.type.bigEndian != (std::endian::native == std::endian::big))
            for (size_t i = 0; i < chunkBytes_; i += each)
                std::reverse(chunk_.begin() + ptrdiff_t(i), chunk_.begin() + ptrdiff_t(i + each));
    }

    ZarrArray array_;
    AxisRoles roles_;
    int channel_, channels_;
    VolumeDesc desc_;
    std::vector<size_t> strides_;  ///< elements between neighbours along each axis of a chunk
    size_t chunkBytes_ = 0, maxFileBytes_ = 0, voxelBytes_ = 1;
    int64_t layer_ = -1, firstRow_ = 0, endRow_ = 0;  ///< the chunks layer_bytes_ holds
    std::vector<uint8_t> layer_bytes_, file_, chunk_;
    zarr::ShardReader shards_;
};

// ---- opening -------------------------------------------------------------------------------

/// What the metadata above an array says of it: its level, transforms and axes.
struct ImageInfo {
    std::optional<AxisRoles> roles;  ///< from OME axes; else from the array
    std::vector<double> scale, translation;
    std::string note;
};

/// Applies a list of OME coordinateTransformations (scale, translation, identity) of `dims`
/// entries after what `info` holds.
void applyTransforms(const std::string& path, const json& list, const std::string& where,
                     size_t dims, ImageInfo& info) {
    if (!list.is_array()) throw IoError(path, where + " coordinateTransformations is not an array");
    for (const json& transform : list) {
        const std::string type =
            text(path, member(path, transform, "type", where + " transform"), "transform type");
        if (type == "identity") continue;
        if (optionalMember(transform, "path"))
            throw IoError(path, where + " " + type + " stored in a file: not supported");
        if (type != "scale" && type != "translation")
            throw IoError(path, where + " transform '" + printable(type) +
                                    "': brickray reads scale and translation");
        const std::vector<double> v =
            realNumbers(path, member(path, transform, type.c_str(), where + " " + type),
                        where + " " + type, dims);
        for (size_t i = 0; i < dims; ++i) {
            if (type == "scale")
                info.scale[i] *= v[i], info.translation[i] *= v[i];
            else
                info.translation[i] += v[i];
        }
    }
}

/// Level `level` of the first multiscale image of `attributes` (an OME .zattrs, or the "ome"
/// attributes of a v3 group): its array into `array`, the rest returned.
ImageInfo readMultiscale(const std::string& path, const json& attributes, const std::string& folder,
                         int level, int version, ZarrArray& array) {
    const json& all = member(path, attributes, "multiscales", "the attributes");
    if (!all.is_array() || all.empty() || !all[0].is_object())
        throw IoError(path, "multiscales " + quoted(all) + ": expected a list of images");
    const json& image = all[0];
    const json& datasets = member(path, image, "datasets", "multiscales[0]");
    if (!datasets.is_array() || datasets.empty())
        throw IoError(path, "datasets " + quoted(datasets) + ": expected a list of levels");
    const int levels = int(std::min<size_t>(datasets.size(), 1000));
    if (level >= levels)
        throw IoError(path, "has " + std::to_string(levels) +
                                " resolution levels: choose one with --level 0.." +
                                std::to_string(levels - 1) + " (not " + std::to_string(level) +
                                ")");
    const json& dataset = datasets[size_t(level)];
    const std::string where = "datasets[" + std::to_string(level) + "]";
    const std::string relative = text(path, member(path, dataset, "path", where), where + " path");
    array = readArray((fs::path(folder) / relative).string(), version);
    const size_t dims = array.shape.size();
    ImageInfo info;
    info.scale.assign(dims, 1.0), info.translation.assign(dims, 0.0);
    if (const json* transforms = optionalMember(dataset, "coordinateTransformations"))
        applyTransforms(path, *transforms, where, dims, info);
    if (const json* transforms = optionalMember(image, "coordinateTransformations"))
        applyTransforms(path, *transforms, "multiscales[0]", dims, info);
    if (const json* axes = optionalMember(image, "axes"))
        info.roles = namedRoles(path, *axes, dims);
    // 0.4 gives the version per image, 0.5 once in the "ome" attributes.
    const json* versionNode = optionalMember(image, "version");
    if (!versionNode) versionNode = optionalMember(attributes, "version");
    const std::string omeVersion =
        versionNode && versionNode->is_string() ? versionNode->get<std::string>() : "?";
    info.note = "ome-zarr " + printable(omeVersion, 16) + " level " + std::to_string(level) +
                " of " + std::to_string(levels) + " (" + printable(relative) + ")";
    return info;
}

/// The volume of `array` that `info` describes, time point 0 and `options.channel`.
std::unique_ptr<VolumeSource> makeSource(const std::string& path, ZarrArray array, ImageInfo info,
                                         const ReaderOptions& options) {
    const size_t dims = array.shape.size();
    // A plain array says nothing of where it lies: spacing 1 from the origin, as a raw file.
    const bool placed = !info.scale.empty();
    if (!placed) info.scale.assign(dims, 1.0), info.translation.assign(dims, 0.0);
    const AxisRoles roles = info.roles ? *info.roles
                            : array.dimensionNames.size() == dims
                                ? namedRoles(array.metaPath, json(array.dimensionNames), dims)
                                : defaultRoles(dims);
    const int64_t channels = roles.channel >= 0 ? array.shape[size_t(roles.channel)] : 1;
    DenseLayout unused;
    const std::string channelNote =
        chooseChannel(array.metaPath, channels, options.channel, unused);
    VolumeDesc desc;
    glm::i64vec3 size;
    glm::dmat3 axes(0.0);
    glm::dvec3 firstCentre;
    for (int a = 0; a < 3; ++a) {
        const size_t d = size_t(roles.space[size_t(a)]);
        size[a] = array.shape[d];
        axes[a][a] = info.scale[d];
        firstCentre[a] = info.translation[d];
    }
    requireValidDims(array.metaPath, size, "shape");
    desc.dims = glm::ivec3(size);
    if (!setAxes(axes, desc)) throw IoError(path, "scale has a zero space factor: no spacing");
    if (placed) desc.origin = cornerFromFirstCentre(firstCentre, desc.spacing, desc.direction);
    desc.type = deliveredType(array.type);
    setNominalRange(desc, array.type);
    std::string note =
        info.note.empty() ? "zarr v" + std::to_string(array.version) + " array" : info.note;
    if (!channelNote.empty()) note += ", " + channelNote;
    if (roles.time >= 0 && array.shape[size_t(roles.time)] > 1)
        note += ", time point 0 of " + std::to_string(array.shape[size_t(roles.time)]);
    if (!roles.unit.empty()) note += ", spacing in " + printable(roles.unit, 32);
    if (typeName(array.type) != voxelTypeName(desc.type)) note += " stored " + typeName(array.type);
    desc.source = describeSource("zarr", path, desc, note);
    return std::make_unique<ZarrSource>(std::move(array), roles, std::max(options.channel, 0),
                                        int(channels), std::move(desc));
}

bool isFile(const fs::path& path) {
    std::error_code error;
    return fs::is_regular_file(path, error);
}

/// The store's folder: `path`, or the folder of a metadata file named as the input.
std::string storeFolder(const std::string& path) {
    const std::string name = fs::path(path).filename().string();
    if ((name == ".zattrs" || name == ".zarray" || name == "zarr.json") && isFile(path))
        return parentFolder(path);
    return path;
}

/// A v3 node: an array, or a group whose attributes hold an OME multiscale image ("ome" in
/// 0.5, the attributes themselves before).
std::unique_ptr<VolumeSource> openV3(const std::string& path, const std::string& folder,
                                     const ReaderOptions& options) {
    const std::string metaPath = (fs::path(folder) / "zarr.json").string();
    const json meta = readObject(metaPath, "Zarr metadata (zarr.json)");
    const json* format = optionalMember(meta, "zarr_format");
    if (!format || *format != 3)
        throw IoError(metaPath,
                      "zarr_format " + (format ? quoted(*format) : "missing") + ": expected 3");
    if (meta.value("node_type", json()) == "array") {
        if (options.level > 0)
            throw IoError(metaPath, "a plain Zarr array has one level: --level " +
                                        std::to_string(options.level) + " does not exist");
        return makeSource(path, readV3Array(folder, metaPath, meta), {}, options);
    }
    const json* attributes = optionalMember(meta, "attributes");
    const json* ome = attributes ? optionalMember(*attributes, "ome") : nullptr;
    if (!ome && attributes && attributes->contains("multiscales")) ome = attributes;
    if (!ome)
        throw IoError(metaPath,
                      "a Zarr group without an OME-Zarr multiscale image "
                      "(attributes.ome.multiscales)");
    ZarrArray array;
    ImageInfo info = readMultiscale(metaPath, *ome, folder, options.level, 3, array);
    return makeSource(path, std::move(array), std::move(info), options);
}

}  // namespace

bool isZarrStore(const std::string& path) {
    std::error_code error;
    const fs::path p(path);
    const std::string name = p.filename().string();
    if (name == ".zattrs" || name == ".zarray" || name == "zarr.json") return isFile(p);
    if (!fs::is_directory(p, error)) return false;
    return isFile(p / ".zattrs") || isFile(p / ".zarray") || isFile(p / "zarr.json") ||
           toLower(name).ends_with(".zarr");
}

std::unique_ptr<VolumeSource> openZarr(const std::string& path, const ReaderOptions& options) {
    if (options.level < 0)
        throw InputError(path + ": --level " + std::to_string(options.level) +
                         ": expected 0 or more");
    if (!options.dataset.empty())
        throw InputError(path +
                         ": --dataset applies to HDF5 files, not to a Zarr store "
                         "(choose with --level and --channel)");
    const std::string folder = storeFolder(path);
    std::error_code error;
    if (!fs::is_directory(folder, error))
        throw IoError(path,
                      "not a folder: a Zarr store is read from its folder (zip stores are "
                      "not supported)");
    const fs::path root(folder);
    if (isFile(root / ".zarray")) {
        if (options.level > 0)
            throw IoError((root / ".zarray").string(),
                          "a plain Zarr array has one level: --level " +
                              std::to_string(options.level) + " does not exist");
        return makeSource(path, readZarray(folder), {}, options);
    }
    if (isFile(root / ".zattrs")) {
        const std::string metaPath = (root / ".zattrs").string();
        const json attributes = readObject(metaPath, "Zarr attributes (.zattrs)");
        if (!attributes.contains("multiscales"))
            throw IoError(metaPath,
                          "a Zarr group without an OME-Zarr multiscale image "
                          "(\"multiscales\"): open one of its arrays");
        ZarrArray array;
        ImageInfo info = readMultiscale(metaPath, attributes, folder, options.level, 2, array);
        return makeSource(path, std::move(array), std::move(info), options);
    }
    if (isFile(root / "zarr.json")) return openV3(path, folder, options);
    throw IoError(path, "not a Zarr store: the folder has no .zattrs, .zarray or zarr.json");
}

}  // namespace brickray::readers
