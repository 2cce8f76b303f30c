/// @file nifti.cpp
/// NIfTI-1 and NIfTI-2 single files (.nii, .nii.gz), header parsed here rather than through
/// libnifti so that a .nii.gz is read in one gzread pass like every other reader.
///
/// The byte order is whatever makes sizeof_hdr read 348 (NIfTI-1) or 540 (NIfTI-2). Scaling
/// (scl_slope, scl_inter) is applied when it changes values, and the volume is then f32. The
/// orientation is the sform's where sform_code > 0, else the qform's (quaternion, qfac in
/// pixdim[0]) where qform_code > 0, else none: its axes give the spacing and the direction,
/// and its translation (the first voxel's centre) the origin, moved to the box corner. The
/// world is NIfTI's RAS+. A sheared sform keeps pixdim's spacing, axis-aligned, and says so in
/// desc.source, which also records the header's fields.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

constexpr int32_t kNifti1HeaderBytes = 348;
constexpr int32_t kNifti2HeaderBytes = 540;

/// Typed reads from the header bytes in the file's byte order.
class HeaderBytes {
  public:
    HeaderBytes(const std::string& bytes, bool swap) : bytes_(bytes), swap_(swap) {}
    template <typename T>
    T at(size_t offset) const {
        std::array<char, sizeof(T)> raw;
        std::memcpy(raw.data(), bytes_.data() + offset, sizeof(T));
        if (swap_) std::reverse(raw.begin(), raw.end());
        return std::bit_cast<T>(raw);
    }
    std::string text(size_t offset, size_t length) const {
        std::string s = bytes_.substr(offset, length);
        return s.substr(0, s.find('\0'));
    }

  private:
    const std::string& bytes_;
    bool swap_;
};

/// What the reader needs from either header version, widened to the NIfTI-2 types.
struct NiftiHeader {
    int version = 1;
    bool bigEndian = false;
    int datatype = 0;
    std::array<int64_t, 8> dim{};
    std::array<double, 8> pixdim{};
    double voxOffset = 0.0;
    double slope = 0.0, intercept = 0.0;
    int qformCode = 0, sformCode = 0;
    glm::dvec3 quatern{0.0}, qoffset{0.0};  ///< quatern_b, c, d; qoffset_x, y, z
    std::array<std::array<double, 4>, 3> srow{};
    std::string magic;
};

/// Where a header version keeps the fields the reader needs (byte offsets of the first
/// element; arrays are consecutive).
struct NiftiOffsets {
    size_t datatype, dim, pixdim, voxOffset, slope, intercept, qformCode, sformCode, qoffset, srow;
};

/// The fields at `at`: NIfTI-2 has NIfTI-1's fields, in wider types (Int for dim, Real for
/// the reals, Code for the form codes, Offset for vox_offset) and at other offsets.
template <typename Int, typename Real, typename Code, typename Offset>
void readFields(const HeaderBytes& h, const NiftiOffsets& at, NiftiHeader& header) {
    header.datatype = h.at<int16_t>(at.datatype);
    for (size_t i = 0; i < 8; ++i) header.dim[i] = h.at<Int>(at.dim + sizeof(Int) * i);
    for (size_t i = 0; i < 8; ++i) header.pixdim[i] = h.at<Real>(at.pixdim + sizeof(Real) * i);
    header.voxOffset = double(h.at<Offset>(at.voxOffset));
    header.slope = h.at<Real>(at.slope);
    header.intercept = h.at<Real>(at.intercept);
    header.qformCode = h.at<Code>(at.qformCode);
    header.sformCode = h.at<Code>(at.sformCode);
    for (int i = 0; i < 3; ++i) {
        // quatern_b, c, d lie just before qoffset_x, y, z in both versions.
        header.quatern[i] = h.at<Real>(at.qoffset + sizeof(Real) * size_t(i) - 3 * sizeof(Real));
        header.qoffset[i] = h.at<Real>(at.qoffset + sizeof(Real) * size_t(i));
    }
    for (size_t row = 0; row < 3; ++row)
        for (size_t c = 0; c < 4; ++c)
            header.srow[row][c] = h.at<Real>(at.srow + sizeof(Real) * (4 * row + c));
}

// The offsets in nifti1.h's nifti_1_header and nifti2.h's nifti_2_header, in the order of
// NiftiOffsets's members.
constexpr NiftiOffsets kNifti1Offsets{70, 40, 76, 108, 112, 116, 252, 254, 268, 280};
constexpr NiftiOffsets kNifti2Offsets{12, 16, 104, 168, 176, 184, 344, 348, 376, 400};

void readNifti1(const HeaderBytes& h, NiftiHeader& header) {
    readFields<int16_t, float, int16_t, float>(h, kNifti1Offsets, header);
    header.magic = h.text(344, 4);
}

void readNifti2(const HeaderBytes& h, NiftiHeader& header) {
    header.magic = h.text(4, 8);
    readFields<int64_t, double, int32_t, int64_t>(h, kNifti2Offsets, header);
}

NiftiHeader parseHeader(const std::string& path, const std::string& bytes) {
    if (bytes.size() < size_t(kNifti1HeaderBytes))
        throw IoError(path, "truncated NIfTI header (" + std::to_string(bytes.size()) + " bytes)");
    NiftiHeader header;
    int32_t size = HeaderBytes(bytes, false).at<int32_t>(0);
    int32_t swapped = HeaderBytes(bytes, true).at<int32_t>(0);
    bool swap = size != kNifti1HeaderBytes && size != kNifti2HeaderBytes;
    if (swap) size = swapped;
    if (size != kNifti1HeaderBytes && size != kNifti2HeaderBytes)
        throw IoError(path, "not a NIfTI file (sizeof_hdr is neither 348 nor 540)");
    header.bigEndian = swap != (std::endian::native == std::endian::big);
    header.version = size == kNifti1HeaderBytes ? 1 : 2;
    if (header.version == 2 && bytes.size() < size_t(kNifti2HeaderBytes))
        throw IoError(path,
                      "truncated NIfTI-2 header (" + std::to_string(bytes.size()) + " bytes)");
    HeaderBytes fields(bytes, swap);
    if (header.version == 1)
        readNifti1(fields, header);
    else
        readNifti2(fields, header);
    return header;
}

StoredType storedType(const std::string& path, int datatype) {
    switch (datatype) {
        case 2:
            return StoredType::U8;
        case 4:
            return StoredType::I16;
        case 512:
            return StoredType::U16;
        case 16:
            return StoredType::F32;
        case 64:
            return StoredType::F64;
        default:
            break;
    }
    const char* name = datatype == 1      ? "binary"
                       : datatype == 8    ? "int32"
                       : datatype == 32   ? "complex64"
                       : datatype == 128  ? "rgb24"
                       : datatype == 256  ? "int8"
                       : datatype == 768  ? "uint32"
                       : datatype == 1024 ? "int64"
                       : datatype == 1280 ? "uint64"
                       : datatype == 2304 ? "rgba32"
                                          : "unknown";
    throw IoError(path, std::string("unsupported type ") + name + " (NIfTI datatype " +
                            std::to_string(datatype) +
                            "; supported: uint8, int16, uint16, "
                            "float32, float64)");
}

/// dims from dim[1..3]; further dimensions (time, components) select the first volume.
glm::ivec3 volumeDims(const std::string& path, const NiftiHeader& header, int64_t& volumes) {
    int64_t rank = header.dim[0];
    if (rank < 1 || rank > 7)
        throw IoError(path, "bad NIfTI dim[0] " + std::to_string(rank) + " (must be 1..7)");
    glm::i64vec3 dims(1);
    for (int axis = 0; axis < std::min<int>(3, int(rank)); ++axis)
        dims[axis] = header.dim[size_t(axis) + 1];
    requireValidDims(path, dims, "NIfTI dim");
    volumes = 1;  // only described; saturates rather than overflows
    for (int64_t i = 4; i <= rank; ++i)
        if (__builtin_mul_overflow(volumes, std::max<int64_t>(header.dim[size_t(i)], 1), &volumes))
            volumes = std::numeric_limits<int64_t>::max();
    return glm::ivec3(dims);
}

/// The qform's rotation (nifti1.h, "quatern_b,c,d"; quatern_to_mat44 in nifti1_io.c), its k
/// axis flipped when qfac (pixdim[0]) is negative.
glm::dmat3 qformRotation(const NiftiHeader& header) {
    double b = header.quatern.x, c = header.quatern.y, d = header.quatern.z;
    double a = 1.0 - (b * b + c * c + d * d);
    if (a < 1e-7) {  // a 180-degree turn: normalise (b, c, d), a = 0
        double n = std::sqrt(b * b + c * c + d * d);
        if (n > 0.0) b /= n, c /= n, d /= n;
        a = 0.0;
    } else {
        a = std::sqrt(a);
    }
    glm::dmat3 r;  // columns
    r[0] = {a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c)};
    r[1] = {2 * (b * c - a * d), a * a + c * c - b * b - d * d, 2 * (c * d + a * b)};
    r[2] = {2 * (b * d + a * c), 2 * (c * d - a * b), a * a + d * d - c * c - b * b};
    if (header.pixdim[0] < 0.0) r[2] = -r[2];
    return r;
}

void setGeometry(const NiftiHeader& header, VolumeDesc& desc, std::string& note) {
    for (int axis = 0; axis < 3; ++axis) {
        double s = std::abs(header.pixdim[size_t(axis) + 1]);
        desc.spacing[axis] = s > 0.0 && std::isfinite(s) ? s : 1.0;
    }
    const glm::dvec3 pixdim = desc.spacing;
    glm::dvec3 firstCentre(0.0);
    glm::dmat3 axes(1.0);
    bool oriented = false;
    if (header.sformCode > 0) {
        firstCentre = {header.srow[0][3], header.srow[1][3], header.srow[2][3]};
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) axes[c][r] = header.srow[size_t(r)][size_t(c)];
        oriented = true;
    } else if (header.qformCode > 0) {
        firstCentre = header.qoffset;
        glm::dmat3 rotation = qformRotation(header);
        for (int c = 0; c < 3; ++c) axes[c] = rotation[c] * pixdim[c];
        oriented = true;
    }
    if (oriented && !setAxes(axes, desc)) {
        desc.spacing = pixdim;
        note = " (sheared sform: drawn axis-aligned with pixdim's spacing)";
    }
    desc.origin = cornerFromFirstCentre(firstCentre, desc.spacing, desc.direction);
}

std::string orientationText(const NiftiHeader& header, int64_t volumes, bool gzip) {
    std::ostringstream os;
    os << "NIfTI-" << header.version << (header.bigEndian ? " big-endian" : "")
       << (gzip ? " gzip" : "") << " qform_code=" << header.qformCode
       << " sform_code=" << header.sformCode << " srow=";
    for (size_t row = 0; row < 3; ++row) {
        os << (row ? ";" : "[");
        for (size_t c = 0; c < 4; ++c) os << (c ? "," : "") << header.srow[row][c];
    }
    os << "] qoffset=" << header.qoffset.x << ',' << header.qoffset.y << ',' << header.qoffset.z;
    if (header.slope != 0.0 && !(header.slope == 1.0 && header.intercept == 0.0))
        os << " scl_slope=" << header.slope << " scl_inter=" << header.intercept;
    if (volumes > 1) os << " (first of " << volumes << " volumes)";
    return os.str();
}

bool isGzip(const std::string& path) {
    std::string head = readHead(path, 2, false);
    return head.size() == 2 && uint8_t(head[0]) == 0x1f && uint8_t(head[1]) == 0x8b;
}

}  // namespace

std::unique_ptr<VolumeSource> openNifti(const std::string& path) {
    requireFile(path);
    const bool gzip = isGzip(path);
    NiftiHeader header = parseHeader(path, readHead(path, size_t(kNifti2HeaderBytes), gzip));
    if (header.magic != "n+1" && header.magic != "n+2")
        throw IoError(path, "NIfTI magic '" + printable(header.magic) +
                                "': only single-file NIfTI (.nii) is supported, not .hdr/.img");
    DenseLayout layout;
    layout.type = storedType(path, header.datatype);
    layout.bigEndian = header.bigEndian;
    const double headerBytes = header.version == 1 ? kNifti1HeaderBytes : kNifti2HeaderBytes;
    if (!(header.voxOffset >= headerBytes))  // also catches NaN
        throw IoError(path, "bad NIfTI vox_offset " + std::to_string(header.voxOffset) +
                                " (the data cannot start inside the header)");
    if (!(header.voxOffset < 0x1p63))  // an offset only if it fits (a NIfTI-1 float can be 1e30)
        throw IoError(path, "bad NIfTI vox_offset " + std::to_string(header.voxOffset) +
                                " (beyond any file)");
    layout.dataOffset = uint64_t(std::floor(header.voxOffset));
    layout.scaled = header.slope != 0.0 && std::isfinite(header.slope) &&
                    std::isfinite(header.intercept) &&
                    !(header.slope == 1.0 && header.intercept == 0.0);
    if (layout.scaled) layout.slope = header.slope, layout.intercept = header.intercept;

    VolumeDesc desc;
    int64_t volumes = 1;
    desc.dims = volumeDims(path, header, volumes);
    desc.type = deliveredType(layout);
    setNominalRange(desc, layout);
    std::string note;
    setGeometry(header, desc, note);
    desc.source =
        describeSource("nifti", path, desc, orientationText(header, volumes, gzip) + note);
    if (gzip) {
        requireInflatable(path, 0, layout.dataOffset, desc, layout.type, "gzip");
        return std::make_unique<DenseFileSource>(desc, layout, openGzipReader(path, 0));
    }
    requireDataBytes(path, layout.dataOffset, desc, layout.type);
    return std::make_unique<DenseFileSource>(desc, layout, openPlainReader(path, 0));
}

}  // namespace brickray::readers
