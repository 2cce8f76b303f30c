/// @file reader_util.h
/// What the volume readers share (private to the bricking stage).
///
/// Every dense format (raw, NRRD, NIfTI, MetaImage) comes down to the same thing: a header that
/// says where a block of X*Y*Z voxels of one stored type starts in a byte stream that may be
/// plain, gzip or zlib. The formats therefore only parse their header and build a
/// DenseFileSource over a ByteReader; slab reading, byte swapping, type conversion and scaling
/// live once here.
///
/// Geometry convention: headers give the world position of the *centre* of voxel (0,0,0)
/// (NRRD "space origin", NIfTI qoffset/srow, MetaImage Offset, an OpenVDB transform), while a
/// VolumeDesc's origin is the box corner (voxel centres at i + 1/2). Readers convert with
/// cornerFromFirstCentre(). Direction cosines (rotations, axis flips) go into
/// VolumeDesc::direction (setAxes()); where a header's axes are sheared, only their lengths
/// are kept and desc.source says so.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <brickray/bricking/readers.h>
#include <brickray/bricking/volume_source.h>

namespace brickray::readers {

// ---- byte streams -------------------------------------------------------------------------

/// Bytes of a (possibly compressed) stream, addressed by offset in the *decompressed* data.
/// Compressed streams cannot seek backwards: reading an earlier offset restarts from the
/// beginning (slower, never wrong); reading forwards never re-reads.
class ByteReader {
  public:
    virtual ~ByteReader() = default;
    /// Reads exactly `bytes` bytes at `offset`; throws IoError when the stream ends early
    /// ("truncated") or is corrupt.
    virtual void read(uint64_t offset, void* destination, size_t bytes) = 0;
};

/// A plain file; offsets count from byte `start` of the file.
std::unique_ptr<ByteReader> openPlainReader(const std::string& path, uint64_t start);
/// A gzip stream (zlib's gzread) that begins at byte `start` of the file.
std::unique_ptr<ByteReader> openGzipReader(const std::string& path, uint64_t start);
/// A zlib (or gzip) stream decoded with inflate, beginning at byte `start` of the file
/// (MetaImage CompressedData).
std::unique_ptr<ByteReader> openInflateReader(const std::string& path, uint64_t start);

/// Size of a file in bytes; throws IoError when it cannot be read.
uint64_t fileSize(const std::string& path);
/// Throws IoError unless `path` is a readable regular file; the message says what it is
/// instead (a directory, a FIFO, a device...).
void requireFile(const std::string& path);
/// The detached data file `name` that `header` names, resolved against the header's folder;
/// throws IoError (naming both files) unless it is a readable regular file.
std::string dataFilePath(const std::string& header, const std::string& name);
/// Up to `bytes` first bytes of a file, decompressed when it is gzip (for format detection).
std::string readHead(const std::string& path, size_t bytes, bool gunzip);

// ---- dense voxel blocks -------------------------------------------------------------------

/// How voxels are stored in a file (f64 is converted to f32 on reading).
enum class StoredType : uint8_t { U8, U16, I16, F32, F64 };

/// Bytes per stored voxel.
size_t storedTypeSize(StoredType type);

/// Where and how the voxels of a dense volume lie in a byte stream.
struct DenseLayout {
    StoredType type = StoredType::U8;
    bool bigEndian = false;
    uint64_t dataOffset = 0;  ///< offset of voxel (0,0,0) in the (decompressed) stream
    double slope = 1.0;       ///< value = stored * slope + intercept (when scaled)
    double intercept = 0.0;
    bool scaled = false;
    int channels = 1;  ///< interleaved values per voxel (the fastest axis)
    int channel = 0;   ///< the one delivered
};

/// The VoxelType a stored type is delivered as (f64 and scaled data become f32).
VoxelType deliveredType(const DenseLayout& layout);
/// Nominal value range of a stored type (scaled when the layout is).
void setNominalRange(VolumeDesc& desc, const DenseLayout& layout);

/// A dense volume read plane by plane from a ByteReader: memory is one plane of stored bytes,
/// allocated by the first readSlab() (opening costs nothing the header's size decides).
class DenseFileSource final : public VolumeSource {
  public:
    DenseFileSource(VolumeDesc desc, DenseLayout layout, std::unique_ptr<ByteReader> reader);
    VolumeDesc desc() const override { return desc_; }
    void readSlab(int z0, int count, float* values, uint8_t* active) override;
    /// Unscaled u8, u16, i16 and f32 files of one channel: one read of the slab's bytes
    /// (swapped if needed).
    bool readStoredSlab(int z0, int count, void* voxels) override;
    /// The same, one read per plane of its rows' bytes.
    bool readStoredRows(int z0, int count, int y0, int y1, void* voxels) override;
    int channels() const override { return layout_.channels; }

  private:
    void convertPlane(float* values) const;

    VolumeDesc desc_;
    DenseLayout layout_;
    std::unique_ptr<ByteReader> reader_;
    size_t planeBytes_ = 0;       ///< stored bytes of one plane
    std::vector<uint8_t> plane_;  ///< one plane for readSlab(), allocated on first use
};

/// Bytes of the voxels of `desc` stored as `type`; throws IoError when they overflow 64 bits.
uint64_t voxelBytes(const std::string& path, const VolumeDesc& desc, StoredType type,
                    int channels = 1);
/// Throws IoError when a plain data file is shorter than `offset` + the voxels of `desc`.
void requireDataBytes(const std::string& path, uint64_t offset, const VolumeDesc& desc,
                      StoredType type, int channels = 1);
/// Throws IoError when `offset` + the voxels of `desc` are more bytes than the deflate stream
/// (gzip or zlib, named by `stream`) from byte `start` of `path` to its end can inflate to.
/// A compressed header's size is checked against the file like an uncompressed one's, before
/// any buffer is sized by it.
void requireInflatable(const std::string& path, uint64_t start, uint64_t offset,
                       const VolumeDesc& desc, StoredType type, std::string_view stream,
                       int channels = 1);
/// The channel `wanted` (ReaderOptions::channel) of a volume of `channels`, into `layout`;
/// throws IoError naming the count and the choices where it is not one of them. Returns the
/// note for desc.source ("channel C of N", empty for one channel).
std::string chooseChannel(const std::string& path, int64_t channels, int wanted,
                          DenseLayout& layout);

// ---- descriptions and geometry ------------------------------------------------------------

/// Box-corner origin from the world position of the centre of voxel (0,0,0).
glm::dvec3 cornerFromFirstCentre(glm::dvec3 firstCentre, glm::dvec3 spacing,
                                 const glm::dmat3& direction = glm::dmat3(1.0));
/// Spacing and direction from the world vectors of one voxel step along each index axis (a
/// header's axes, the columns of `axes`): the spacing is their lengths, the direction their
/// unit vectors made exactly orthonormal. Returns false, setting only the spacing (of the
/// non-zero, finite axes), where the axes are degenerate or sheared by more than 1e-3 (then
/// the volume stays axis-aligned and the caller notes it).
bool setAxes(const glm::dmat3& axes, VolumeDesc& desc);
/// "FORMAT:PATH (XxYxZ TYPE)" plus `extra` (e.g. orientation) when not empty.
std::string describeSource(std::string_view format, const std::string& path, const VolumeDesc& desc,
                           std::string_view extra = {});
/// Throws IoError unless every dimension is in [1, 2^31) and the voxel count fits in memory
/// arithmetic; `what` names the header field.
void requireValidDims(const std::string& path, glm::i64vec3 dims, std::string_view what);

// ---- text headers -------------------------------------------------------------------------

/// The lines of a text header and where the bytes after it start.
struct TextHeader {
    std::vector<std::string> lines;  ///< without line terminators ("\n" or "\r\n")
    uint64_t endOffset = 0;          ///< file offset just after the last line read
    bool complete = false;           ///< the last line satisfied `isLast` (else: end of file)
};
/// Reads lines until one for which `isLast` is true (included) or the end of the file; throws
/// IoError when the header exceeds `maxBytes` (binary data that is not a header).
TextHeader readTextHeader(const std::string& path, bool (*isLast)(std::string_view line),
                          size_t maxBytes = size_t(1) << 20);

std::string_view trim(std::string_view text);
std::string toLower(std::string_view text);
/// Whitespace-separated words.
std::vector<std::string> splitWords(std::string_view text);
/// Parses a whole number or throws IoError(path, "bad FIELD value 'TEXT'").
int64_t parseInteger(const std::string& path, std::string_view field, std::string_view text);
/// Parses a floating-point number or throws IoError(path, "bad FIELD value 'TEXT'").
double parseReal(const std::string& path, std::string_view field, std::string_view text);
/// Folder part of a path ("." for a bare file name), for data files named relative to a header.
std::string parentFolder(const std::string& path);
/// `name` resolved against `folder` unless absolute.
std::string resolveRelative(const std::string& folder, const std::string& name);
/// Natural order of file names: "slice2" before "slice10".
bool naturalLess(const std::string& a, const std::string& b);

// ---- the readers --------------------------------------------------------------------------

std::unique_ptr<VolumeSource> openRaw(const std::string& path, const ReaderOptions& options);
std::unique_ptr<VolumeSource> openNrrd(const std::string& path, int channel = -1);
std::unique_ptr<VolumeSource> openNifti(const std::string& path);
std::unique_ptr<VolumeSource> openMetaImage(const std::string& path, int channel = -1);
/// A folder of 2D slices or a multi-page TIFF.
std::unique_ptr<VolumeSource> openTiff(const std::string& path);
/// `grid` empty: the first float, double or int32 grid.
std::unique_ptr<VolumeSource> openVdb(const std::string& path, const std::string& grid);
/// "gen:NAME[:SIZE]".
std::unique_ptr<VolumeSource> openGenerator(const std::string& spec);

}  // namespace brickray::readers
