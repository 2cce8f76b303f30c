/// @file vdb_check.cpp
/// OpenVDB 10 trusts every length and count in a file: a string length of 4e9 is a 4 GB
/// std::string before the read fails, a root node that claims 4e9 children loops 4e9 times on
/// a failed stream, an uncompressed chunk longer than its node is read past the node's buffer.
/// This walk reads the file's structure the way OpenVDB 10.0.1 reads it (io/Archive.cc,
/// io/File.cc, io/GridDescriptor.cc, MetaMap.cc, io/DelayedLoadMetadata.cc, math/Maps.h,
/// io/Compression.h and .cc, tree/RootNode.h, InternalNode.h, LeafNode.h) and refuses, with an
/// IoError, any length or count the bytes left in the file cannot hold, before OpenVDB reads
/// it. After it passes, what OpenVDB allocates is bounded by a small multiple of the file's size
/// (a node's table per node read, a string or chunk no longer than the file).
///
/// The walk reads masks and chunk headers through a small cache and skips value chunks by their
/// sizes, so it costs a fraction of OpenVDB's read (it decompresses nothing). It checks more
/// than OpenVDB does where the format leaves no choice in a valid file, so that its model of
/// the file and OpenVDB's cannot drift apart: the uuid is 36 hex digits and dashes (OpenVDB's
/// `is >> uuid` would skip whitespace), a fixed-size metadata value's size is the type's size
/// (OpenVDB reads the type's size whatever the file says), root keys are aligned and unique (a
/// repeated child key leaks the first child and changes the order the buffers are read in), a
/// grid's topology ends at its descriptor's block offset and its buffers at its end offset.
///
/// Scope: file format versions 222 to 224 (OpenVDB writes 224 since 4.0; 222 added per-grid
/// compression and the node value metadata this walk relies on); older and newer files are
/// refused by name. Trees: the standard 5-4-3 float, double and int32 trees, with or without
/// half-float storage. A file with grid offsets (io::File) has every grid's header walked and
/// the tree of only the grid that will be read. A file without them (io::Stream) is read whole
/// by io::File::open, so it is walked whole, inline, the same way; such a file with a grid of
/// another type (vec3s, points) is refused, as this walk cannot bound that grid's tree.
#include "vdb_check.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <set>
#include <sstream>

#include <openvdb/io/Compression.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/openvdb.h>

#include <brickray/core/error.h>

namespace brickray::readers {
namespace {

constexpr uint32_t kMinVersion = 222;  // OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION
constexpr uint32_t kMaxVersion = 224;  // OPENVDB_FILE_VERSION_MULTIPASS_IO
constexpr uint32_t kCompressZip = 0x1, kCompressActiveMask = 0x2, kCompressBlosc = 0x4;
constexpr size_t kBloscHeaderBytes = 16;
constexpr uint64_t kBloscPadBytes = 128;  // compression::bloscCompress pads short arrays
constexpr size_t kLeafMaskBytes = 64;     // a leaf's 8^3 value mask
constexpr int32_t kRootChildDim = 4096;   // a root child (32^3 of 16^3 of 8^3) is 4096 wide

/// Reads a file by offset through a small cache: masks and headers are read, value chunks
/// skipped, and a read or skip past the end fails with what was being read and where.
class FileCursor {
  public:
    FileCursor(const std::string& path, std::vector<VdbField>* fields)
        : path_(path), cache_(kCacheBytes), fields_(fields) {
        fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        struct stat info {};
        if (fd_ < 0 || ::fstat(fd_, &info) != 0)
            throw IoError(path, std::string("cannot open: ") + std::strerror(errno));
        size_ = uint64_t(info.st_size);
    }
    ~FileCursor() { ::close(fd_); }
    FileCursor(const FileCursor&) = delete;
    FileCursor& operator=(const FileCursor&) = delete;

    uint64_t size() const { return size_; }
    uint64_t pos() const { return pos_; }
    uint64_t left() const { return size_ - pos_; }
    void seek(uint64_t to) { pos_ = to; }
    /// Named in every failure from here on ("grid 'density': ").
    void setContext(std::string context) { context_ = std::move(context); }

    [[noreturn]] void fail(const std::string& what) const {
        throw IoError(path_, "corrupt OpenVDB file: " + context_ + what + " (at byte " +
                                 std::to_string(pos_) + " of " + std::to_string(size_) + ")");
    }
    void need(uint64_t bytes, const char* what) const {
        if (bytes > left())
            fail(std::string(what) + " of " + std::to_string(bytes) +
                 " bytes runs past the end of the file");
    }
    void skip(uint64_t bytes, const char* what) {
        need(bytes, what);
        pos_ += bytes;
    }
    void read(void* out, size_t bytes, const char* what) {
        need(bytes, what);
        if (pos_ < cacheStart_ || pos_ + bytes > cacheStart_ + cacheBytes_) fill(bytes);
        std::memcpy(out, cache_.data() + (pos_ - cacheStart_), bytes);
        pos_ += bytes;
    }
    template <typename T>
    T get(const char* what) {
        T value;
        read(&value, sizeof(T), what);
        return value;
    }
    /// get() of a length or count, noted in the field list when there is one.
    template <typename T>
    T length(const char* what) {
        note(pos_, sizeof(T));
        return get<T>(what);
    }
    void note(uint64_t offset, uint32_t bytes, bool allOnesMeansNone = false) {
        if (fields_) fields_->push_back({offset, bytes, allOnesMeansNone});
    }
    /// A length-prefixed string (openvdb::readString): a uint32 length, then the bytes.
    std::string string(const char* what) {
        const uint32_t length = this->length<uint32_t>(what);
        need(length, what);
        std::string text(length, '\0');
        if (length > 0) read(text.data(), length, what);
        return text;
    }

  private:
    static constexpr size_t kCacheBytes = size_t(64) << 10;

    /// Loads the cache from pos_, growing it for a read longer than it (a long string).
    void fill(size_t bytes) {
        if (cache_.size() < bytes) cache_.resize(bytes);
        size_t want = size_t(std::min<uint64_t>(cache_.size(), left()));
        size_t got = 0;
        while (got < want) {
            ssize_t n = ::pread(fd_, cache_.data() + got, want - got, off_t(pos_ + got));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) throw IoError(path_, std::string("cannot read: ") + std::strerror(errno));
            got += size_t(n);
        }
        cacheStart_ = pos_, cacheBytes_ = got;
    }

    std::string path_;
    int fd_ = -1;
    uint64_t size_ = 0, pos_ = 0;
    std::vector<char> cache_;
    uint64_t cacheStart_ = 0;
    size_t cacheBytes_ = 0;
    std::string context_;
    std::vector<VdbField>* fields_;
};

uint32_t littleEndian32(const unsigned char* bytes) {
    return uint32_t(bytes[0]) | uint32_t(bytes[1]) << 8 | uint32_t(bytes[2]) << 16 |
           uint32_t(bytes[3]) << 24;
}

std::string inQuotes(const std::string& text) {
    return "'" + printable(text) + "'";
}

/// The value sizes of the trees the walk knows: bytes per value, and per value stored as half
/// (0: not a floating-point type, never stored as half).
struct TreeType {
    const char* name;
    uint32_t valueBytes;
    uint32_t halfBytes;
};
constexpr TreeType kTreeTypes[] = {
    {"Tree_float_5_4_3", 4, 2}, {"Tree_double_5_4_3", 8, 2}, {"Tree_int32_5_4_3", 4, 0}};

const TreeType* findTreeType(const std::string& name) {
    for (const TreeType& type : kTreeTypes)
        if (name == type.name) return &type;
    return nullptr;
}

/// The header (Archive::readHeader): magic, format version (before 211 as major, minor and
/// patch), library version, the grid offsets flag, the 36-character uuid.
void walkHeader(FileCursor& in, VdbLayout& layout) {
    if (in.get<int64_t>("the magic number") != int64_t(0x56444220)) in.fail("not a VDB file");
    uint32_t version = in.get<uint32_t>("the format version");
    if (version < 211) {  // 1.x files: major, minor and patch numbers
        uint32_t minor = in.get<uint32_t>("the format version"),
                 patch = in.get<uint32_t>("the format version");
        version = uint32_t(uint64_t(version) * 100 + uint64_t(minor) * 10 + patch);
    }
    if (version < kMinVersion || version > kMaxVersion)
        in.fail("format version " + std::to_string(version) +
                " is not one brickray reads (222 to 224)");
    layout.fileVersion = version;
    in.skip(8, "the library version");
    layout.hasGridOffsets = in.get<char>("the grid offsets flag") != 0;
    char uuid[36];
    in.read(uuid, sizeof(uuid), "the uuid");
    for (int i = 0; i < 36; ++i) {
        bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        if (dash ? uuid[i] != '-' : !std::isxdigit(static_cast<unsigned char>(uuid[i])))
            in.fail("the uuid is not 36 hex digits and dashes");
    }
}

/// DelayedLoadMetadata::readValue: a per-leaf mask byte and compressed size, each array stored
/// raw or as one blosc chunk whose header says how much it unpacks to (OpenVDB reserves that).
void walkDelayedLoad(FileCursor& in, uint32_t numBytes) {
    if (numBytes == 0) return;
    const uint64_t start = in.pos();
    const uint32_t count = in.length<uint32_t>("delayed-load metadata count");
    // One entry per leaf, and a leaf costs at least its value mask in the file.
    if (uint64_t(count) > in.size() / kLeafMaskBytes)
        in.fail("delayed-load metadata count " + std::to_string(count) +
                " exceeds the leaves "
                "the file can hold");
    auto array = [&](uint32_t bytes, uint64_t rawBytes, const char* what) {
        if (bytes == 0) return in.skip(rawBytes, what);
        in.need(bytes, what);
        unsigned char header[kBloscHeaderBytes];
        if (bytes < kBloscHeaderBytes) in.fail(std::string(what) + " is shorter than a header");
        in.read(header, sizeof(header), what);
        // OpenVDB pads an array under 128 bytes to 128 before compressing it.
        const uint64_t unpacked = littleEndian32(header + 4);
        if (unpacked > std::max<uint64_t>(rawBytes, kBloscPadBytes) ||
            littleEndian32(header + 12) != bytes)
            in.fail(std::string(what) + "'s blosc header does not match its sizes");
        in.skip(bytes - kBloscHeaderBytes, what);
    };
    array(in.length<uint32_t>("delayed-load mask size"), count, "delayed-load mask");
    in.note(in.pos(), 4, /*allOnesMeansNone=*/true);
    const uint32_t sizesBytes = in.get<uint32_t>("delayed-load sizes size");
    if (sizesBytes != UINT32_MAX) array(sizesBytes, uint64_t(count) * 8, "delayed-load sizes");
    const uint64_t used = in.pos() - start;
    if (used < numBytes) in.skip(numBytes - used, "delayed-load metadata");
}

/// MetaMap::readMeta: a count, then per entry a name, a type name, a size and the value. Sets
/// `halfFloat`, when given, to the grid's "is_saved_as_half_float": GridBase::saveFloatAsHalf()
/// reads it from the metadata (readMeta replaces what the descriptor's "_HalfFloat" set), and
/// the tree is read by it.
void walkMetadata(FileCursor& in, const char* what, bool* halfFloat = nullptr) {
    const uint32_t count = in.length<uint32_t>(what);
    if (count > in.left() / 12)  // each entry: two string lengths and a value size at least
        in.fail(std::string(what) + " count " + std::to_string(count) +
                " exceeds what the file can hold");
    for (uint32_t i = 0; i < count; ++i) {
        const std::string name = in.string("a metadata name");
        const std::string type = in.string("a metadata type name");
        const uint32_t numBytes = in.length<uint32_t>("a metadata value size");
        if (!openvdb::Metadata::isRegisteredType(type) || type == "string") {
            in.skip(numBytes, "a metadata value");  // raw bytes, or the string's characters
        } else if (type == openvdb::io::DelayedLoadMetadata::staticTypeName()) {
            walkDelayedLoad(in, numBytes);
        } else {
            // A typed value is read at its type's size, whatever size the file gives.
            const uint32_t fixed = openvdb::Metadata::createMetadata(type)->size();
            if (numBytes != fixed)
                in.fail("metadata " + inQuotes(name) + " of type " + inQuotes(type) + " has " +
                        std::to_string(numBytes) + " bytes, not " + std::to_string(fixed));
            if (type == "bool") {
                const uint8_t value = uint8_t(in.get<char>("a metadata value"));
                if (value > 1)
                    in.fail("metadata " + inQuotes(name) + " is a bool that is neither 0 nor 1");
                if (halfFloat && name == openvdb::GridBase::META_SAVE_HALF_FLOAT)
                    *halfFloat = value != 0;
                continue;
            }
            in.skip(fixed, "a metadata value");
        }
        if (halfFloat && name == openvdb::GridBase::META_SAVE_HALF_FLOAT)
            in.fail("metadata " + inQuotes(name) + " is not a bool");
    }
}

/// The payload of each registered map's read() (math/Maps.h), in bytes: Vec3d fields and Mat4d.
uint64_t mapBytes(const std::string& type) {
    if (type == "AffineMap" || type == "UnitaryMap") return 128;
    if (type == "ScaleMap" || type == "UniformScaleMap") return 5 * 24;
    if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap") return 6 * 24;
    if (type == "TranslationMap") return 24;
    return 0;
}

/// Transform::read: the map's type name, then the map. A frustum holds a bounding box, taper,
/// depth and a second, affine map (written by its type name too).
void walkTransform(FileCursor& in) {
    const std::string type = in.string("the transform's map type");
    if (!openvdb::math::MapRegistry::isRegistered(type))
        in.fail("unknown transform map type " + inQuotes(type));
    if (type == "NonlinearFrustumMap") {
        in.skip(48 + 16, "the frustum map");
        if (in.string("the frustum's second map type") != "AffineMap")
            in.fail("the frustum's second map is not an AffineMap");
        in.skip(128, "the frustum's affine map");
        return;
    }
    const uint64_t bytes = mapBytes(type);
    if (bytes == 0) in.fail("transform map type " + inQuotes(type) + " is not one brickray checks");
    in.skip(bytes, "the transform map");
}

/// What a grid's header says about how its tree is stored.
struct GridStorage {
    uint32_t compression = 0;
    bool halfFloat = false;
};

/// A grid's header in the file: compression flags, metadata, transform.
GridStorage walkGridHeader(FileCursor& in) {
    GridStorage storage;
    storage.compression = in.get<uint32_t>("the grid's compression flags");
    walkMetadata(in, "grid metadata", &storage.halfFloat);
    walkTransform(in);
    return storage;
}

/// The topology and buffers of a 5-4-3 tree (Tree, RootNode, InternalNode and LeafNode
/// readTopology and readBuffers, io::readCompressedValues), skipping every value chunk.
class TreeWalk {
  public:
    TreeWalk(FileCursor& in, uint32_t compression, const TreeType& type, bool storedAsHalf)
        : in_(in),
          compression_(compression),
          valueBytes_(type.valueBytes),
          dataBytes_(storedAsHalf && type.halfBytes ? type.halfBytes : type.valueBytes),
          fromHalf_(storedAsHalf && type.halfBytes) {}

    void topology() {
        decompress_ = true;  // see chunk()
        in_.skip(4, "the tree's buffer count");
        in_.skip(valueBytes_, "the background value");
        const uint32_t numTiles = in_.length<uint32_t>("the root's tile count");
        const uint32_t numChildren = in_.length<uint32_t>("the root's child count");
        if (numTiles > in_.left() / (12 + valueBytes_ + 1))
            in_.fail("root tile count " + std::to_string(numTiles) + " exceeds the file");
        for (uint32_t i = 0; i < numTiles; ++i) {
            rootKey("a root tile");
            in_.skip(valueBytes_, "a root tile value");
            if (uint8_t(in_.get<char>("a root tile's active flag")) > 1)
                in_.fail("a root tile's active flag is neither 0 nor 1");
        }
        // A child holds at least its two masks and a value metadata byte.
        if (numChildren > in_.left() / (12 + 2 * 4096 + 1))
            in_.fail("root child count " + std::to_string(numChildren) + " exceeds the file");
        for (uint32_t i = 0; i < numChildren; ++i) {
            children_.push_back({rootKey("a root child"), {}});
            internalTopology(2, children_.back().leafValuesOn);
        }
    }

    /// RootNode::readBuffers visits its children in key order, not in the file's order.
    void buffers() {
        decompress_ = false;
        std::sort(children_.begin(), children_.end(),
                  [](const RootChild& a, const RootChild& b) { return a.key < b.key; });
        for (const RootChild& child : children_)
            for (uint16_t on : child.leafValuesOn) {
                in_.skip(kLeafMaskBytes, "a leaf's value mask");  // read from the topology
                values(512, on);
            }
    }

  private:
    struct RootChild {
        std::array<int32_t, 3> key;
        std::vector<uint16_t> leafValuesOn;  // per leaf, in file order: its active voxels
    };

    std::array<int32_t, 3> rootKey(const char* what) {
        std::array<int32_t, 3> key;
        for (int32_t& c : key) c = in_.get<int32_t>(what);
        for (int32_t c : key)
            if (c % kRootChildDim != 0) in_.fail(std::string(what) + "'s origin is not aligned");
        if (!keys_.insert(key).second) in_.fail(std::string(what) + "'s origin is repeated");
        return key;
    }

    /// An internal node of level 2 (32^3) or 1 (16^3): child mask, value mask, the values,
    /// then each child in the child mask's order.
    void internalTopology(int level, std::vector<uint16_t>& leafValuesOn) {
        const size_t numValues = level == 2 ? 32768 : 4096;
        std::vector<uint64_t> childMask(numValues / 64), valueMask(numValues / 64);
        in_.read(childMask.data(), numValues / 8, "an internal node's child mask");
        in_.read(valueMask.data(), numValues / 8, "an internal node's value mask");
        values(numValues, countOn(valueMask));
        for (size_t word = 0; word < childMask.size(); ++word)
            for (uint64_t bits = childMask[word]; bits; bits &= bits - 1) {
                if (level == 2) {
                    internalTopology(1, leafValuesOn);
                } else {
                    uint64_t mask[kLeafMaskBytes / 8];
                    in_.read(mask, sizeof(mask), "a leaf's value mask");
                    leafValuesOn.push_back(uint16_t(countOn({mask, mask + 8})));
                }
            }
    }

    static size_t countOn(const std::vector<uint64_t>& mask) {
        size_t on = 0;
        for (uint64_t word : mask) on += size_t(std::popcount(word));
        return on;
    }

    /// io::readCompressedValues: a metadata byte, up to two inactive values and a selection
    /// mask, then the values (only the active ones under mask compression, unless the byte
    /// says all are stored).
    void values(size_t numValues, size_t numOn) {
        const int8_t metadata = in_.get<int8_t>("a node's value metadata");
        if (metadata == 2 || metadata == 4 || metadata == 5)
            in_.skip(valueBytes_ * (metadata == 5 ? 2 : 1), "a node's inactive values");
        if (metadata == 3 || metadata == 4 || metadata == 5)
            in_.skip(numValues / 8, "a node's selection mask");
        size_t count = numValues;
        if ((compression_ & kCompressActiveMask) && metadata != 6) count = numOn;
        if (fromHalf_ && count == 0) return;  // HalfReader reads nothing for no values
        chunk(uint64_t(count) * dataBytes_);
    }

    /// io::readData: raw values, or a zip or blosc chunk with its int64 size (negative: stored
    /// raw, and then exactly the values' size: OpenVDB reads that many into the node).
    void chunk(uint64_t bytes) {
        if (!(compression_ & (kCompressBlosc | kCompressZip)))
            return in_.skip(bytes, "a node's values");
        const int64_t size = in_.length<int64_t>("a chunk size");
        if (size <= 0) {
            if (size != -int64_t(bytes))
                in_.fail("a raw chunk of " + std::to_string(size) + " bytes where the node's " +
                         std::to_string(bytes) + " are expected");
            return in_.skip(bytes, "a raw chunk");
        }
        in_.need(uint64_t(size), "a compressed chunk");
        if (decompress_) return decompress(size, bytes);
        if (!(compression_ & kCompressBlosc)) return in_.skip(uint64_t(size), "a zip chunk");
        // blosc_decompress_ctx trusts the header's compressed size: it must be the chunk's.
        if (uint64_t(size) < kBloscHeaderBytes) in_.fail("a blosc chunk shorter than a header");
        unsigned char header[kBloscHeaderBytes];
        in_.note(in_.pos() + 4, 4), in_.note(in_.pos() + 12, 4);
        in_.read(header, sizeof(header), "a blosc header");
        if (littleEndian32(header + 4) != bytes || littleEndian32(header + 12) != uint64_t(size))
            in_.fail("a blosc chunk's header does not match its sizes");
        in_.skip(uint64_t(size) - kBloscHeaderBytes, "a blosc chunk");
    }

    /// A node read by readTopology is not yet in the tree when its values are decompressed, so
    /// OpenVDB leaks it (up to 264 KiB) when they do not decompress: the topology's chunks
    /// (one per internal node, a small part of the file) are decompressed here by OpenVDB's own
    /// functions. The leaves' chunks, read into nodes the tree owns, are only skipped.
    void decompress(int64_t size, uint64_t bytes) {
        std::string framed(8 + size_t(size), '\0');
        std::memcpy(framed.data(), &size, 8);
        in_.read(framed.data() + 8, size_t(size), "a compressed chunk");
        std::istringstream stream(framed);
        std::vector<char> values(bytes);
        try {
            if (compression_ & kCompressBlosc) {
                if (size_t(size) < kBloscHeaderBytes ||
                    littleEndian32(reinterpret_cast<unsigned char*>(framed.data()) + 8 + 12) !=
                        uint64_t(size))
                    in_.fail("a blosc chunk's header does not match its size");
                openvdb::io::bloscFromStream(stream, values.data(), bytes);
            } else {
                openvdb::io::unzipFromStream(stream, values.data(), bytes);
            }
        } catch (const openvdb::Exception& e) {
            in_.fail(std::string("a node's values do not decompress: ") + e.what());
        }
    }

    FileCursor& in_;
    bool decompress_ = false;
    uint32_t compression_;
    uint32_t valueBytes_, dataBytes_;
    bool fromHalf_;
    std::vector<RootChild> children_;
    std::set<std::array<int32_t, 3>> keys_;
};

/// GridDescriptor::read: unique name, type name (with "_HalfFloat"), instance parent, and the
/// grid, block and end offsets.
VdbGridEntry walkDescriptor(FileCursor& in) {
    static const std::string kHalf = "_HalfFloat";
    VdbGridEntry entry;
    entry.uniqueName = in.string("a grid name");
    entry.gridName = entry.uniqueName.substr(0, entry.uniqueName.find('\x1e'));
    in.setContext("grid " + inQuotes(entry.gridName) + ": ");
    entry.type = in.string("a grid type name");
    if (entry.type.ends_with(kHalf)) {
        entry.half = true;
        entry.type.resize(entry.type.size() - kHalf.size());
    }
    entry.instanceParent = in.string("an instance parent name");
    if (!openvdb::GridBase::isRegistered(entry.type))
        in.fail("grid type " + inQuotes(entry.type) + " is not registered");
    int64_t offsets[3];
    for (int64_t& offset : offsets) offset = in.length<int64_t>("the grid's offsets");
    entry.gridPos = uint64_t(offsets[0]), entry.blockPos = uint64_t(offsets[1]),
    entry.endPos = uint64_t(offsets[2]);
    return entry;
}

/// The grid's tree, from after its header; with offsets, it must end where they say.
void walkTree(FileCursor& in, const VdbLayout& layout, const VdbGridEntry& entry,
              const GridStorage& storage) {
    const TreeType* type = findTreeType(entry.type);
    if (!type)
        in.fail("its type " + inQuotes(entry.type) +
                (layout.hasGridOffsets ? std::string(" is not one brickray reads")
                                       : " cannot be checked in a file without grid offsets"));
    TreeWalk walk(in, storage.compression, *type, storage.halfFloat);
    walk.topology();
    if (layout.hasGridOffsets && in.pos() != entry.blockPos)
        in.fail("the topology does not end at the buffers' offset " +
                std::to_string(entry.blockPos));
    walk.buffers();
    if (layout.hasGridOffsets && in.pos() != entry.endPos)
        in.fail("the buffers do not end at the grid's end offset " + std::to_string(entry.endPos));
}

/// Each descriptor, its grid's header at the grid offset, then the next descriptor at the end
/// offset (File::readGridDescriptors). The offsets go forward, so nothing is read twice.
void walkGridsWithOffsets(FileCursor& in, VdbLayout& layout, int32_t count) {
    for (int32_t i = 0; i < count; ++i) {
        VdbGridEntry entry = walkDescriptor(in);
        // An instance has no buffers: OpenVDB leaves its block offset 0.
        const bool instance = !entry.instanceParent.empty();
        const uint64_t headerEnd = instance ? entry.endPos : entry.blockPos;
        if (entry.gridPos < in.pos() || entry.gridPos > headerEnd || headerEnd > entry.endPos ||
            entry.endPos > in.size())
            in.fail("grid offsets " + std::to_string(int64_t(entry.gridPos)) + ", " +
                    std::to_string(int64_t(entry.blockPos)) + ", " +
                    std::to_string(int64_t(entry.endPos)) + " are out of order or past the end");
        in.seek(entry.gridPos);
        walkGridHeader(in);
        if (in.pos() > headerEnd) in.fail("the grid's header runs past its end");
        in.seek(entry.endPos);
        layout.grids.push_back(std::move(entry));
    }
}

/// io::File::open on a file without offsets reads every grid whole, one after the other.
void walkGridsInline(FileCursor& in, VdbLayout& layout, int32_t count) {
    for (int32_t i = 0; i < count; ++i) {
        VdbGridEntry entry = walkDescriptor(in);
        const GridStorage storage = walkGridHeader(in);
        if (entry.instanceParent.empty()) walkTree(in, layout, entry, storage);
        layout.grids.push_back(std::move(entry));
    }
}

/// The descriptors File::findDescriptor(name) may pick: those of that grid name, or of the
/// name without a "[N]" index (a superset: walking one more grid is only slower).
std::vector<const VdbGridEntry*> findGrids(const VdbLayout& layout, const std::string& name) {
    std::string stripped = name;
    if (name.ends_with(']') && name.find('[') != std::string::npos) stripped.resize(name.find('['));
    std::vector<const VdbGridEntry*> found;
    for (const VdbGridEntry& entry : layout.grids)
        if (entry.gridName == name || entry.gridName == stripped) found.push_back(&entry);
    return found;
}

/// The name File::readGridByName looks the instance parent up by (nameAsString).
std::string parentLookupName(const std::string& parent) {
    size_t sep = parent.find('\x1e');
    if (sep == std::string::npos) return parent;
    return parent.substr(0, sep) + "[" + parent.substr(sep + 1) + "]";
}

}  // namespace

VdbLayout checkVdbFile(const std::string& path, std::vector<VdbField>* fields) {
    FileCursor in(path, fields);
    VdbLayout layout;
    walkHeader(in, layout);
    walkMetadata(in, "file metadata");
    const int32_t count = in.length<int32_t>("the grid count");
    // A descriptor holds three string lengths and three offsets at least.
    if (count < 0 || uint64_t(count) > in.left() / 36)
        in.fail("grid count " + std::to_string(count) + " does not fit in the file");
    if (layout.hasGridOffsets)
        walkGridsWithOffsets(in, layout, count);
    else
        walkGridsInline(in, layout, count);
    return layout;
}

void checkVdbGrid(const std::string& path, const VdbLayout& layout, const std::string& name,
                  std::vector<VdbField>* fields) {
    if (!layout.hasGridOffsets) return;  // walked whole by checkVdbFile
    FileCursor in(path, fields);
    const std::vector<const VdbGridEntry*> named = findGrids(layout, name);
    std::vector<const VdbGridEntry*> grids = named;
    for (const VdbGridEntry* grid : named)
        if (!grid->instanceParent.empty()) {
            std::vector<const VdbGridEntry*> parents =
                findGrids(layout, parentLookupName(grid->instanceParent));
            grids.insert(grids.end(), parents.begin(), parents.end());
        }
    for (const VdbGridEntry* grid : grids) {
        if (!grid->instanceParent.empty()) continue;  // its tree is its parent's
        in.setContext("grid " + inQuotes(grid->gridName) + ": ");
        in.seek(grid->gridPos);
        const GridStorage storage = walkGridHeader(in);
        walkTree(in, layout, *grid, storage);
    }
}

}  // namespace brickray::readers
