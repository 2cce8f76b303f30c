/// @file hdf5.cpp
/// HDF5 volumes through libhdf5's C API: a 3D dataset named by path (--dataset), an Imaris
/// file's image (/DataSet/ResolutionLevel r/TimePoint t/Channel c/Data), a BigDataViewer view
/// (t%05d/s%02d/LEVEL/cells, with its XML's transform: bdv_xml.h), or a file's only 3D numeric
/// dataset.
///
/// HDF5 stores a dataset in C order, slowest axis first: shape (Z, Y, X) is brickray's (X, Y, Z),
/// so a z-slab is a hyperslab of whole planes (or of rows, for banded bricking) and one H5Dread.
/// libhdf5 converts the stored type to the one asked for (float for readSlab(), the delivered
/// type for readStoredSlab(): the same values either way) and decodes the chunks' filters
/// (deflate, shuffle, and plugins found on HDF5_PLUGIN_PATH). Memory stays bounded: besides the
/// caller's slab there is only libhdf5's chunk cache, sized to hold two layers of chunks across
/// the plane, so that reading planes in z order decodes each chunk once; it is capped at
/// kMaxChunkCacheBytes (wider planes decode a chunk again for each slab that touches it:
/// slower, never wrong). An Imaris dataset is padded to whole chunks: the image is its first
/// ImageSizeX x Y x Z voxels. BigDataViewer stores u16 voxels as i16 cells (its loader reads them
/// as unsigned): they are delivered as the u16 they hold.
///
/// libhdf5 reports an error by printing its error stack. That is turned off, for each thread that
/// calls in (the error state is per thread, and the bricker reads ahead on another one), and the
/// stack's innermost message goes into an IoError that names the file.
#include "hdf5_reader.h"

#include <algorithm>
#include <charconv>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <hdf5.h>

#include <brickray/core/error.h>

#include "bdv_xml.h"
#include "reader_util.h"

namespace brickray::readers {
namespace {

/// The chunk cache's limit, per open dataset.
constexpr uint64_t kMaxChunkCacheBytes = uint64_t(256) << 20;
/// Links walked when listing a file's datasets for a message (a bound on files of millions).
constexpr size_t kMaxVisitedLinks = 100000;
/// Datasets named in one message.
constexpr size_t kMaxListedDatasets = 12;
/// Imaris groups counted (resolution levels, time points, channels).
constexpr int kMaxImarisGroups = 100000;

/// Turns off libhdf5's printing of its errors, for the calling thread.
void silenceHdf5() {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

/// The innermost message of this thread's libhdf5 error stack as " (libhdf5: MESSAGE)", or ""
/// when the stack is empty; clears the stack.
std::string hdf5Reason() {
    std::string message;
    auto innermost = [](unsigned n, const H5E_error2_t* error, void* data) -> herr_t {
        if (n == 0 && error->desc) *static_cast<std::string*>(data) = error->desc;
        return 0;
    };
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &message);
    H5Eclear2(H5E_DEFAULT);
    return message.empty() ? "" : " (libhdf5: " + message + ")";
}

/// An HDF5 identifier (file, dataset, dataspace, type, property list, attribute), released when
/// it goes: H5Idec_ref closes any kind.
class Hid {
  public:
    Hid() = default;
    explicit Hid(hid_t id) : id_(id) {}
    Hid(Hid&& other) noexcept : id_(std::exchange(other.id_, -1)) {}
    Hid& operator=(Hid&& other) noexcept {
        std::swap(id_, other.id_);
        return *this;
    }
    Hid(const Hid&) = delete;
    Hid& operator=(const Hid&) = delete;
    ~Hid() {
        if (id_ >= 0) H5Idec_ref(id_);
    }
    hid_t get() const { return id_; }
    explicit operator bool() const { return id_ >= 0; }

  private:
    hid_t id_ = -1;
};

/// `id` owned, or an IoError naming the file, `what` failed and libhdf5's reason.
Hid require(hid_t id, const std::string& path, const std::string& what) {
    if (id < 0) throw IoError(path, what + hdf5Reason());
    return Hid(id);
}

/// Throws IoError like require() when `status` reports a failure.
void check(herr_t status, const std::string& path, const std::string& what) {
    if (status < 0) throw IoError(path, what + hdf5Reason());
}

/// The file read-only, without the file lock: a reader changes nothing, and locking fails on
/// the network file systems that large volumes often live on.
Hid openFile(const std::string& path) {
    Hid access = require(H5Pcreate(H5P_FILE_ACCESS), path, "cannot create a property list");
#if H5_VERSION_GE(1, 10, 7)
    check(H5Pset_file_locking(access.get(), false, true), path, "cannot turn file locking off");
#endif
    return require(H5Fopen(path.c_str(), H5F_ACC_RDONLY, access.get()), path,
                   "cannot open as an HDF5 file");
}

/// True when the object at the absolute path `name` exists (every link on the way included:
/// H5Lexists fails, rather than answers, on a missing group in the middle).
bool exists(hid_t file, const std::string& name) {
    for (size_t end = 0; end != std::string::npos;) {
        end = name.find('/', end + 1);
        std::string prefix = name.substr(0, end);
        if (prefix.size() > 1 && H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return H5Oexists_by_name(file, name.c_str(), H5P_DEFAULT) > 0;
}

// ---- types ---------------------------------------------------------------------------------

/// brickray's name of a stored number type ("u8" ... "f64"), or "" when it does not read it.
std::string storedTypeName(hid_t type) {
    const size_t bytes = H5Tget_size(type);
    const std::string bits = std::to_string(bytes * 8);
    switch (H5Tget_class(type)) {
        case H5T_INTEGER:
            if (bytes != 1 && bytes != 2 && bytes != 4) return "";
            return (H5Tget_sign(type) == H5T_SGN_2 ? "i" : "u") + bits;
        case H5T_FLOAT:
            if (bytes != 2 && bytes != 4 && bytes != 8) return "";
            return "f" + bits;
        default:
            return "";
    }
}

/// A stored type for messages: its name, or what it is when brickray does not read it.
std::string describeType(hid_t type) {
    std::string name = storedTypeName(type);
    if (!name.empty()) return name;
    const std::string bits = std::to_string(H5Tget_size(type) * 8);
    switch (H5Tget_class(type)) {
        case H5T_INTEGER:
            return bits + "-bit integers";
        case H5T_FLOAT:
            return bits + "-bit floats";
        case H5T_STRING:
            return "strings";
        case H5T_COMPOUND:
            return "a compound type";
        case H5T_ENUM:
            return "an enum";
        case H5T_ARRAY:
            return "an array type";
        default:
            return "a type that is not a number";
    }
}

/// The VoxelType a stored type is delivered as: exact where one holds every value, else f32.
VoxelType voxelTypeFor(const std::string& stored) {
    if (stored == "u8") return VoxelType::U8;
    if (stored == "u16") return VoxelType::U16;
    if (stored == "i8" || stored == "i16") return VoxelType::I16;
    return VoxelType::F32;
}

/// The native libhdf5 type of a VoxelType in memory.
hid_t memoryType(VoxelType type) {
    switch (type) {
        case VoxelType::U8:
            return H5T_NATIVE_UINT8;
        case VoxelType::U16:
            return H5T_NATIVE_UINT16;
        case VoxelType::I16:
            return H5T_NATIVE_INT16;
        case VoxelType::F32:
            return H5T_NATIVE_FLOAT;
    }
    return H5T_NATIVE_FLOAT;
}

/// The nominal value range of a stored type (the bricker measures the real one): the whole
/// range of an integer type, [0, 1] for floats.
void setNominalRange(VolumeDesc& desc, const std::string& stored) {
    const std::pair<const char*, std::pair<double, double>> ranges[] = {
        {"u8", {0.0, 255.0}},         {"i8", {-128.0, 127.0}},
        {"u16", {0.0, 65535.0}},      {"i16", {-32768.0, 32767.0}},
        {"u32", {0.0, 4294967295.0}}, {"i32", {-2147483648.0, 2147483647.0}}};
    desc.valueMin = 0.0, desc.valueMax = 1.0;
    for (const auto& [name, range] : ranges)
        if (stored == name) desc.valueMin = range.first, desc.valueMax = range.second;
}

// ---- datasets ------------------------------------------------------------------------------

/// What a dataset holds, for choosing one and for messages.
struct DatasetInfo {
    std::string name;            ///< absolute path in the file
    std::vector<hsize_t> shape;  ///< slowest axis first; empty for a scalar
    std::string typeText;        ///< describeType()
    bool numeric = false;        ///< a type brickray reads
};

DatasetInfo describeDataset(hid_t dataset, std::string name) {
    DatasetInfo info;
    info.name = std::move(name);
    Hid space(H5Dget_space(dataset));
    const int rank = space ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (rank > 0 && rank <= H5S_MAX_RANK) {
        info.shape.resize(size_t(rank));
        if (H5Sget_simple_extent_dims(space.get(), info.shape.data(), nullptr) < 0)
            info.shape.clear();
    }
    Hid type(H5Dget_type(dataset));
    info.typeText = type ? describeType(type.get()) : "an unreadable type";
    info.numeric = type && !storedTypeName(type.get()).empty();
    return info;
}

/// "(19, 23, 37)", as h5py and NumPy write a shape.
std::string shapeText(const std::vector<hsize_t>& shape) {
    std::string text = "(";
    for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
    return text + (shape.size() == 1 ? ",)" : ")");
}

std::string datasetText(const DatasetInfo& info) {
    return info.name + " " + shapeText(info.shape) + " " + info.typeText;
}

bool isVolume(const DatasetInfo& info) {
    return info.shape.size() == 3 && info.numeric;
}

/// Every dataset reachable by hard links from the root (at most kMaxVisitedLinks links walked),
/// in name order. Where the walk fails (a damaged group), `failure` (if given) gets libhdf5's
/// reason.
std::vector<DatasetInfo> listDatasets(hid_t file, std::string* failure = nullptr) {
    struct Walk {
        std::vector<DatasetInfo> datasets;
        size_t links = 0;
    } walk;
    // Called by libhdf5 for each link below the root: nothing here may throw through it.
    auto visit = [](hid_t group, const char* name, const H5L_info_t* link, void* data) -> herr_t {
        auto& w = *static_cast<Walk*>(data);
        if (++w.links > kMaxVisitedLinks) return 1;  // stop; enough for a message
        if (link->type != H5L_TYPE_HARD) return 0;
        Hid object(H5Oopen(group, name, H5P_DEFAULT));
        if (object && H5Iget_type(object.get()) == H5I_DATASET)
            w.datasets.push_back(describeDataset(object.get(), "/" + std::string(name)));
        return 0;
    };
    if (H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, visit, &walk) < 0 && failure)
        *failure = hdf5Reason();
    H5Eclear2(H5E_DEFAULT);
    return walk.datasets;
}

/// The datasets of a list for a message, at most kMaxListedDatasets of them.
std::string listText(const std::vector<DatasetInfo>& datasets) {
    std::string text;
    for (size_t i = 0; i < datasets.size() && i < kMaxListedDatasets; ++i)
        text += (i ? ", " : "") + datasetText(datasets[i]);
    if (datasets.size() > kMaxListedDatasets)
        text += " and " + std::to_string(datasets.size() - kMaxListedDatasets) + " more";
    return text;
}

/// The 3D numeric datasets of the file, for a message: " (its 3D datasets: ...)" or a note
/// that it has none.
std::string volumesNote(hid_t file) {
    std::vector<DatasetInfo> volumes = listDatasets(file);
    std::erase_if(volumes, [](const DatasetInfo& info) { return !isVolume(info); });
    if (volumes.empty()) return " (the file has no 3D numeric dataset)";
    return " (its 3D datasets: " + listText(volumes) + ")";
}

/// The dataset's chunk cache (in `access`) holds two layers of its chunks across the plane,
/// capped at kMaxChunkCacheBytes. libhdf5 hashes a chunk by its index in the row-major grid of
/// chunks, so a table of more slots than two layers' chunks never puts two of them in one.
void sizeChunkCache(hid_t dataset, hid_t access) {
    Hid create(H5Dget_create_plist(dataset));
    if (!create || H5Pget_layout(create.get()) != H5D_CHUNKED) return;
    hsize_t chunk[3] = {1, 1, 1};
    Hid space(H5Dget_space(dataset));
    hsize_t shape[3] = {1, 1, 1};
    Hid type(H5Dget_type(dataset));
    if (!space || !type || H5Pget_chunk(create.get(), 3, chunk) != 3 ||
        H5Sget_simple_extent_dims(space.get(), shape, nullptr) != 3)
        return;
    const uint64_t across =
        ((shape[1] + chunk[1] - 1) / chunk[1]) * ((shape[2] + chunk[2] - 1) / chunk[2]);
    const uint64_t chunkBytes = uint64_t(chunk[0] * chunk[1] * chunk[2]) * H5Tget_size(type.get());
    const uint64_t bytes = std::min(2 * across * chunkBytes, kMaxChunkCacheBytes);
    const uint64_t slots = std::clamp<uint64_t>(2 * across + 1, 521, uint64_t(1) << 24);
    if (bytes > (uint64_t(1) << 20))  // libhdf5's default is 1 MiB
        H5Pset_chunk_cache(access, size_t(slots), size_t(bytes), 0.75);
}

/// A filter that this libhdf5 cannot apply (a compressor whose plugin is missing) refused with
/// its name, before any read fails on it.
void requireFilters(const std::string& path, hid_t dataset, const std::string& name) {
    Hid create(H5Dget_create_plist(dataset));
    const int filters = create ? H5Pget_nfilters(create.get()) : 0;
    for (int i = 0; i < filters; ++i) {
        unsigned flags = 0, config = 0;
        size_t values = 0;
        char filterName[64] = {};
        const H5Z_filter_t filter = H5Pget_filter2(create.get(), unsigned(i), &flags, &values,
                                                   nullptr, sizeof filterName, filterName, &config);
        if (filter >= 0 && H5Zfilter_avail(filter) <= 0)
            throw IoError(path, "dataset " + name + " is compressed with HDF5 filter " +
                                    std::to_string(filter) + " (" + printable(filterName) +
                                    "), which this libhdf5 lacks (is its plugin on "
                                    "HDF5_PLUGIN_PATH?)");
    }
    H5Eclear2(H5E_DEFAULT);
}

/// Opens dataset `name` with its chunk cache sized for reading in z-slabs.
Hid openDataset(const std::string& path, hid_t file, const std::string& name) {
    Hid probe =
        require(H5Dopen2(file, name.c_str(), H5P_DEFAULT), path, "cannot open dataset " + name);
    requireFilters(path, probe.get(), name);
    Hid access = require(H5Pcreate(H5P_DATASET_ACCESS), path, "cannot create a property list");
    sizeChunkCache(probe.get(), access.get());
    return require(H5Dopen2(file, name.c_str(), access.get()), path, "cannot open dataset " + name);
}

// ---- the source ----------------------------------------------------------------------------

/// A volume that is the first desc.dims (x, y, z) voxels of a 3D dataset of shape (Z, Y, X)
/// (an Imaris image is cropped from a dataset padded to whole chunks), read by hyperslabs.
/// `unsignedBits`: an i16 dataset whose bits are u16 values (BigDataViewer's convention).
class Hdf5Source final : public VolumeSource {
  public:
    Hdf5Source(std::string path, std::string name, Hid file, Hid dataset, VolumeDesc desc,
               int channels, bool unsignedBits)
        : path_(std::move(path)),
          name_(std::move(name)),
          file_(std::move(file)),
          dataset_(std::move(dataset)),
          desc_(std::move(desc)),
          channels_(channels),
          unsignedBits_(unsignedBits) {}
    VolumeDesc desc() const override { return desc_; }
    void readSlab(int z0, int count, float* values, uint8_t* /*active*/) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        if (!unsignedBits_) return read(z0, count, 0, desc_.dims.y, H5T_NATIVE_FLOAT, values);
        std::vector<uint16_t> bits(size_t(count) * size_t(desc_.dims.y) * size_t(desc_.dims.x));
        read(z0, count, 0, desc_.dims.y, H5T_NATIVE_INT16, bits.data());
        std::copy(bits.begin(), bits.end(), values);
    }
    /// Every stored type: libhdf5 converts to the delivered one as readSlab() to float.
    bool readStoredSlab(int z0, int count, void* voxels) override {
        return readStoredRows(z0, count, 0, desc_.dims.y, voxels);
    }
    bool readStoredRows(int z0, int count, int y0, int y1, void* voxels) override {
        BR_CHECK(z0 >= 0 && count >= 0 && z0 + count <= desc_.dims.z);
        BR_CHECK(y0 >= 0 && y0 <= y1 && y1 <= desc_.dims.y);
        read(z0, count, y0, y1, unsignedBits_ ? H5T_NATIVE_INT16 : memoryType(desc_.type), voxels);
        return true;
    }
    int channels() const override { return channels_; }

  private:
    /// Rows [y0, y1) of planes [z0, z0 + count) as `memory`-typed values into `out`.
    void read(int z0, int count, int y0, int y1, hid_t memory, void* out) {
        if (count == 0 || y0 == y1) return;
        silenceHdf5();
        const std::string what = "cannot read planes " + std::to_string(z0) + ".." +
                                 std::to_string(z0 + count - 1) + " of dataset " + name_;
        Hid space = require(H5Dget_space(dataset_.get()), path_, what);
        const hsize_t start[3] = {hsize_t(z0), hsize_t(y0), 0};
        const hsize_t size[3] = {hsize_t(count), hsize_t(y1 - y0), hsize_t(desc_.dims.x)};
        check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, size, nullptr),
              path_, what);
        Hid slab = require(H5Screate_simple(3, size, nullptr), path_, what);
        check(H5Dread(dataset_.get(), memory, slab.get(), space.get(), H5P_DEFAULT, out), path_,
              what);
    }

    std::string path_, name_;
    Hid file_, dataset_;
    VolumeDesc desc_;
    int channels_;
    bool unsignedBits_;
};

/// The dataset `name` as a volume of `dims` (x, y, z; the dataset's own when 0), checked to be
/// 3D, numeric and at least that large, described in desc.source as `format`:`described` (the
/// XML of a BigDataViewer file) with `note`.
struct VolumeRequest {
    std::string name;
    glm::ivec3 dims{0};
    glm::dvec3 spacing{1.0}, origin{0.0};
    glm::dmat3 direction{1.0};
    std::string format = "hdf5", described, note;
    int channels = 1;
    bool unsignedBits = false;  ///< i16 read as the u16 it stands for (BigDataViewer)
};

std::unique_ptr<VolumeSource> openVolume(const std::string& path, Hid file,
                                         const VolumeRequest& request) {
    const std::string& name = request.name;
    if (!exists(file.get(), name))
        throw IoError(path, "has no dataset " + printable(name) + volumesNote(file.get()));
    {
        Hid object =
            require(H5Oopen(file.get(), name.c_str(), H5P_DEFAULT), path, "cannot open " + name);
        if (H5Iget_type(object.get()) != H5I_DATASET)
            throw IoError(path, name + " is a group, not a dataset" + volumesNote(file.get()));
    }
    Hid dataset = openDataset(path, file.get(), name);
    const DatasetInfo info = describeDataset(dataset.get(), name);
    if (info.shape.size() != 3)
        throw IoError(path, "dataset " + datasetText(info) + " is " +
                                std::to_string(info.shape.size()) +
                                "D: a volume needs 3 dimensions");
    Hid type = require(H5Dget_type(dataset.get()), path, "cannot read the type of " + name);
    const std::string stored = storedTypeName(type.get());
    if (stored.empty())
        throw IoError(path, "dataset " + name + " holds " + info.typeText +
                                ": not supported (u8, i8, u16, i16, u32, i32, f16, f32, f64)");
    const glm::i64vec3 shape(int64_t(info.shape[2]), int64_t(info.shape[1]),
                             int64_t(info.shape[0]));
    requireValidDims(path, shape, "dataset shape " + shapeText(info.shape));
    VolumeDesc desc;
    desc.dims = request.dims == glm::ivec3(0) ? glm::ivec3(shape) : request.dims;
    if (glm::any(glm::greaterThan(glm::i64vec3(desc.dims), shape)))
        throw IoError(path, "image size " + std::to_string(desc.dims.x) + "x" +
                                std::to_string(desc.dims.y) + "x" + std::to_string(desc.dims.z) +
                                " (x, y, z) is larger than dataset " + datasetText(info));
    desc.spacing = request.spacing;
    desc.origin = request.origin;
    desc.direction = request.direction;
    const bool unsignedBits = request.unsignedBits && stored == "i16";
    desc.type = unsignedBits ? VoxelType::U16 : voxelTypeFor(stored);
    setNominalRange(desc, unsignedBits ? "u16" : stored);
    std::string extra = request.note.empty() ? "dataset " + name : request.note;
    if (stored != voxelTypeName(desc.type)) extra += " stored " + stored;
    if (!request.described.empty()) extra += " data " + path;
    desc.source = describeSource(request.format,
                                 request.described.empty() ? path : request.described, desc, extra);
    return std::make_unique<Hdf5Source>(path, name, std::move(file), std::move(dataset), desc,
                                        request.channels, unsignedBits);
}

// ---- attributes ----------------------------------------------------------------------------

/// The text of attribute `name` of `object`: a string of fixed or variable length, an array of
/// them joined (Imaris writes numbers as arrays of one-character strings), or numbers written
/// out. nullopt where it is absent or unreadable.
std::optional<std::string> attributeText(hid_t object, const char* name) {
    if (H5Aexists(object, name) <= 0) return std::nullopt;
    Hid attribute(H5Aopen(object, name, H5P_DEFAULT));
    Hid type(attribute ? H5Aget_type(attribute.get()) : -1);
    Hid space(attribute ? H5Aget_space(attribute.get()) : -1);
    if (!type || !space) return std::nullopt;
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    if (count < 1 || count > 4096) return std::nullopt;
    const H5T_class_t kind = H5Tget_class(type.get());
    std::string text;
    if (kind == H5T_INTEGER || kind == H5T_FLOAT) {
        std::vector<double> values(static_cast<size_t>(count));
        if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, values.data()) < 0) return std::nullopt;
        for (double value : values) {
            char number[32];
            auto end = std::to_chars(number, number + sizeof number, value).ptr;
            text += (text.empty() ? "" : " ") + std::string(number, end);
        }
    } else if (kind == H5T_STRING && H5Tis_variable_str(type.get()) > 0) {
        std::vector<char*> strings(size_t(count), nullptr);
        Hid memory(H5Tcopy(H5T_C_S1));
        if (!memory || H5Tset_size(memory.get(), H5T_VARIABLE) < 0 ||
            H5Tset_cset(memory.get(), H5Tget_cset(type.get())) < 0 ||
            H5Aread(attribute.get(), memory.get(), strings.data()) < 0)
            return std::nullopt;
        for (char* s : strings) {
            if (s) text += s;
            H5free_memory(s);
        }
    } else if (kind == H5T_STRING) {
        std::vector<char> bytes(size_t(count) * H5Tget_size(type.get()));
        if (H5Aread(attribute.get(), type.get(), bytes.data()) < 0) return std::nullopt;
        for (char c : bytes)
            if (c != '\0') text += c;
    } else {
        return std::nullopt;
    }
    return text;
}

/// Attribute `name` of `object` as a number, nullopt where it is absent; IoError where it is
/// there and not a number.
std::optional<double> attributeNumber(const std::string& path, hid_t object,
                                      const std::string& where, const char* name) {
    std::optional<std::string> text = attributeText(object, name);
    H5Eclear2(H5E_DEFAULT);
    if (!text) return std::nullopt;
    return parseReal(path, where + " attribute " + name, *text);
}

/// Three attributes `prefix`X/Y/Z (or `prefix`0/1/2) as whole numbers, nullopt when any is absent.
std::optional<glm::ivec3> attributeSize(const std::string& path, hid_t object,
                                        const std::string& where, const std::string& prefix,
                                        const char* axes) {
    glm::ivec3 size;
    for (int a = 0; a < 3; ++a) {
        const std::string name = prefix + axes[a];
        std::optional<double> value = attributeNumber(path, object, where, name.c_str());
        if (!value) return std::nullopt;
        if (!(*value >= 1.0 && *value < 2147483647.0) || *value != double(int64_t(*value)))
            throw IoError(path, where + " attribute " + name + " is " +
                                    printable(std::to_string(*value)) + ": not a size");
        size[a] = int(*value);
    }
    return size;
}

// ---- Imaris --------------------------------------------------------------------------------

/// chooseChannel() for channels that are separate datasets (Imaris channels, BigDataViewer
/// setups): the same checks and messages, no interleaved layout.
std::string chooseView(const std::string& path, int64_t channels, int wanted) {
    DenseLayout interleaved;
    return chooseChannel(path, channels, wanted, interleaved);
}

/// How many groups `parent` + "N" exist, N from 0 (resolution levels, time points, channels).
int countGroups(hid_t file, const std::string& parent) {
    int count = 0;
    while (count < kMaxImarisGroups && exists(file, parent + std::to_string(count))) ++count;
    return count;
}

bool isImaris(hid_t file) {
    return exists(file, "/DataSet/ResolutionLevel 0/TimePoint 0");
}

/// The image of an Imaris file: level `options.level`, time point 0, channel `options.channel`,
/// cropped to its ImageSizeX/Y/Z (the dataset is padded to whole chunks); spacing from the
/// extents /DataSetInfo/Image ExtMin0..2 and ExtMax0..2 (the box's corners, the same at every
/// level) over the level's size, origin at ExtMin.
std::unique_ptr<VolumeSource> openImaris(const std::string& path, Hid file,
                                         const ReaderOptions& options) {
    const hid_t f = file.get();
    const int levels = countGroups(f, "/DataSet/ResolutionLevel ");
    if (options.level >= levels)
        throw IoError(path, "has " + std::to_string(levels) +
                                " resolution levels: choose one with --level 0.." +
                                std::to_string(levels - 1) + " (not " +
                                std::to_string(options.level) + ")");
    const std::string level = "/DataSet/ResolutionLevel " + std::to_string(options.level);
    const int times = countGroups(f, level + "/TimePoint ");
    const int channels = countGroups(f, level + "/TimePoint 0/Channel ");
    std::string channelNote = chooseView(path, channels, options.channel);
    const int channel = std::max(options.channel, 0);
    VolumeRequest request;
    const std::string group = level + "/TimePoint 0/Channel " + std::to_string(channel);
    request.name = group + "/Data";
    request.channels = channels;

    Hid channelGroup =
        require(H5Oopen(f, group.c_str(), H5P_DEFAULT), path, "cannot open " + group);
    std::optional<glm::ivec3> size =
        attributeSize(path, channelGroup.get(), group, "ImageSize", "XYZ");
    std::optional<glm::ivec3> size0;
    glm::dvec3 extMin(0.0), extMax(0.0);
    bool extents = exists(f, "/DataSetInfo/Image");
    if (extents) {
        const std::string info = "/DataSetInfo/Image";
        Hid image = require(H5Oopen(f, info.c_str(), H5P_DEFAULT), path, "cannot open " + info);
        size0 = attributeSize(path, image.get(), info, "", "XYZ");
        if (!size0) size0 = attributeSize(path, image.get(), info, "ImageSize", "XYZ");
        for (int a = 0; a < 3 && extents; ++a) {
            const std::string low = "ExtMin" + std::to_string(a);
            const std::string high = "ExtMax" + std::to_string(a);
            std::optional<double> min = attributeNumber(path, image.get(), info, low.c_str());
            std::optional<double> max = attributeNumber(path, image.get(), info, high.c_str());
            extents = min && max && *max > *min;
            if (extents) extMin[a] = *min, extMax[a] = *max;
        }
    }
    if (!size && options.level == 0) size = size0;
    if (size) request.dims = *size;
    std::string notes =
        "imaris level " + std::to_string(options.level) + " of " + std::to_string(levels);
    if (!channelNote.empty()) notes += ", " + channelNote;
    if (times > 1) notes += ", time point 0 of " + std::to_string(times);
    if (extents && size) {
        request.spacing = (extMax - extMin) / glm::dvec3(*size);
        request.origin = extMin;
    } else {
        notes += ", no extents (spacing 1)";
    }
    request.note = notes;
    return openVolume(path, std::move(file), request);
}

// ---- BigDataViewer -------------------------------------------------------------------------

/// "s%02d" of a setup id, "t%05d" of a time point: BigDataViewer's group names.
std::string bdvGroup(char prefix, int value, int digits) {
    std::string number = std::to_string(value);
    return prefix + std::string(size_t(std::max(0, digits - int(number.size()))), '0') + number;
}

/// The resolution factors (x, y, z) of each level of setup `id`: its "resolutions" table (levels
/// x 3); one level of factors 1 where there is none.
std::vector<glm::dvec3> bdvResolutions(const std::string& path, hid_t file, int id) {
    const std::string name = "/" + bdvGroup('s', id, 2) + "/resolutions";
    if (!exists(file, name)) return {glm::dvec3(1.0)};
    Hid dataset =
        require(H5Dopen2(file, name.c_str(), H5P_DEFAULT), path, "cannot open dataset " + name);
    Hid space = require(H5Dget_space(dataset.get()), path, "cannot read the shape of " + name);
    hsize_t shape[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space.get()) != 2 ||
        H5Sget_simple_extent_dims(space.get(), shape, nullptr) != 2 || shape[1] != 3 ||
        shape[0] < 1 || shape[0] > 64)
        throw IoError(path, name + " is not a table of 1 to 64 levels of 3 factors");
    std::vector<double> values(static_cast<size_t>(shape[0]) * 3);
    check(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          path, "cannot read " + name);
    std::vector<glm::dvec3> levels;
    for (size_t l = 0; l < size_t(shape[0]); ++l) {
        const glm::dvec3 factors(values[l * 3], values[l * 3 + 1], values[l * 3 + 2]);
        if (!(factors.x >= 1.0 && factors.y >= 1.0 && factors.z >= 1.0 && factors.x < 1e9 &&
              factors.y < 1e9 && factors.z < 1e9))
            throw IoError(path, name + " level " + std::to_string(l) +
                                    " has a factor that is not in [1, 1e9)");
        levels.push_back(factors);
    }
    return levels;
}

/// One BigDataViewer view: what the HDF5 file does not say.
struct BdvView {
    int setup = 0;                ///< the setup's id
    int timepoint = 0;            ///< t%05d
    int setups = 1;               ///< how many (channels())
    glm::dmat3 axes{1.0};         ///< world vector of one full-resolution voxel step per axis
    glm::dvec3 translation{0.0};  ///< world position of the centre of voxel (0, 0, 0)
    std::string described;        ///< the XML, or "" for an .h5 opened alone
    std::string note;
};

/// Level `level` of a view: t/s/level/cells, whose voxel i covers full-resolution voxels s*i to
/// s*i + s - 1 (s the level's factors), its centre at s*i + (s - 1)/2 (BDV's mipmap transform).
std::unique_ptr<VolumeSource> openBdvView(const std::string& path, Hid file, const BdvView& view,
                                          int level) {
    const std::vector<glm::dvec3> factors = bdvResolutions(path, file.get(), view.setup);
    const int levels = int(factors.size());
    if (level >= levels)
        throw IoError(path, "has " + std::to_string(levels) +
                                " resolution levels: choose one with --level 0.." +
                                std::to_string(levels - 1) + " (not " + std::to_string(level) +
                                ")");
    const glm::dvec3 s = factors[size_t(level)];
    glm::dmat3 axes = view.axes;
    for (int a = 0; a < 3; ++a) axes[a] *= s[a];
    VolumeDesc geometry;
    std::string note = "bdv level " + std::to_string(level) + " of " + std::to_string(levels);
    if (!view.note.empty()) note += ", " + view.note;
    if (!setAxes(axes, geometry)) note += ", sheared transform: drawn axis-aligned";
    VolumeRequest request;
    request.name = "/" + bdvGroup('t', view.timepoint, 5) + "/" + bdvGroup('s', view.setup, 2) +
                   "/" + std::to_string(level) + "/cells";
    request.format = "bdv";
    request.described = view.described;
    request.channels = view.setups;
    request.unsignedBits = true;
    request.spacing = geometry.spacing;
    request.direction = geometry.direction;
    request.origin = cornerFromFirstCentre(view.translation + view.axes * (0.5 * (s - 1.0)),
                                           geometry.spacing, geometry.direction);
    request.note = note;
    return openVolume(path, std::move(file), request);
}

bool isBdvFile(hid_t file) {
    return exists(file, "/s00") && exists(file, "/t00000");
}

/// A BigDataViewer .h5 opened without its XML: setups s00, s01... as channels, time point 0,
/// and no transform (the XML holds it), which the description says.
std::unique_ptr<VolumeSource> openBdvAlone(const std::string& path, Hid file,
                                           const ReaderOptions& options) {
    int setups = 0;
    while (setups < 100 && exists(file.get(), "/" + bdvGroup('s', setups, 2))) ++setups;
    BdvView view;
    view.note = chooseView(path, setups, options.channel);
    view.note +=
        std::string(view.note.empty() ? "" : ", ") + "without its XML: no transform (spacing 1)";
    view.setup = std::max(options.channel, 0);
    view.setups = setups;
    return openBdvView(path, std::move(file), view, options.level);
}

/// With no --dataset: the file's only 3D numeric dataset.
std::unique_ptr<VolumeSource> openOnlyVolume(const std::string& path, Hid file) {
    std::string failure;
    std::vector<DatasetInfo> datasets = listDatasets(file.get(), &failure);
    std::vector<DatasetInfo> volumes;
    for (const DatasetInfo& info : datasets)
        if (isVolume(info)) volumes.push_back(info);
    // A walk that failed may have missed datasets: choosing the only one found could be wrong.
    if (!failure.empty())
        throw IoError(path, "cannot list the datasets of the HDF5 file" + failure +
                                (datasets.empty() ? "" : "; found " + listText(datasets)));
    if (volumes.size() == 1) {
        VolumeRequest request;
        request.name = volumes[0].name;
        return openVolume(path, std::move(file), request);
    }
    if (datasets.empty()) throw IoError(path, "HDF5 file holds no dataset");
    if (volumes.empty())
        throw IoError(path, "HDF5 file holds no 3D numeric dataset: " + listText(datasets));
    throw IoError(path, "HDF5 file holds " + std::to_string(volumes.size()) +
                            " 3D datasets: choose one with --dataset: " + listText(volumes));
}

}  // namespace

std::unique_ptr<VolumeSource> openHdf5(const std::string& path, const ReaderOptions& options) {
    silenceHdf5();
    requireFile(path);
    if (options.level < 0)
        throw InputError(path + ": --level " + std::to_string(options.level) +
                         ": expected 0 or more");
    Hid file = openFile(path);
    const bool imaris = options.dataset.empty() && isImaris(file.get());
    const bool bdv = options.dataset.empty() && !imaris && isBdvFile(file.get());
    if (!imaris && !bdv && options.level > 0)
        throw InputError(path +
                         ": --level applies to Imaris and BigDataViewer files, not to a "
                         "plain HDF5 dataset");
    if (!imaris && !bdv && options.channel > 0)
        throw InputError(path +
                         ": --channel applies to Imaris and BigDataViewer files, not to a "
                         "plain HDF5 dataset");
    if (imaris) return openImaris(path, std::move(file), options);
    if (bdv) return openBdvAlone(path, std::move(file), options);
    if (options.dataset.empty()) return openOnlyVolume(path, std::move(file));
    VolumeRequest request;
    request.name = options.dataset.starts_with('/') ? options.dataset : "/" + options.dataset;
    return openVolume(path, std::move(file), request);
}

std::unique_ptr<VolumeSource> openBdv(const std::string& path, const ReaderOptions& options) {
    silenceHdf5();
    if (options.level < 0)
        throw InputError(path + ": --level " + std::to_string(options.level) +
                         ": expected 0 or more");
    if (!options.dataset.empty())
        throw InputError(path +
                         ": --dataset applies to HDF5 files, not to a BigDataViewer XML "
                         "(its views are chosen with --channel and --level)");
    const BdvXml xml = readBdvXml(path);
    const std::string channelNote = chooseView(path, int64_t(xml.setups.size()), options.channel);
    const BdvSetup& setup = xml.setups[size_t(std::max(options.channel, 0))];
    BdvView view;
    view.setup = setup.id;
    view.timepoint = xml.timepoint;
    view.setups = int(xml.setups.size());
    view.axes = setup.axes;
    view.translation = setup.translation;
    view.described = path;
    view.note = "setup " + std::to_string(setup.id);
    if (!setup.name.empty()) view.note += " '" + printable(setup.name) + "'";
    if (!channelNote.empty()) view.note += ", " + channelNote;
    if (xml.timepoints > 1)
        view.note += ", time point " + std::to_string(xml.timepoint) + " of " +
                     std::to_string(xml.timepoints);
    if (!setup.registered) view.note += ", no registration: voxelSize as spacing";
    requireFile(xml.hdf5Path);
    return openBdvView(xml.hdf5Path, openFile(xml.hdf5Path), view, options.level);
}

}  // namespace brickray::readers
