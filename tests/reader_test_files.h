// Test inputs for the reader suites: a small volume with known values in every stored type,
// encoders for it (either byte order, gzip, zlib), and a checker that reads a VolumeSource in
// several slab patterns and compares every voxel exactly.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include <brickray/bricking/volume_source.h>

namespace brickray::test {

/// Stored types the tests write (f64 is delivered as f32).
enum class StoredKind { U8, U16, I16, F32, F64 };

/// Every kind, for loops over types.
inline const StoredKind kAllKinds[] = {StoredKind::U8, StoredKind::U16, StoredKind::I16,
                                       StoredKind::F32, StoredKind::F64};
/// The kinds every reader must support natively.
inline const StoredKind kNativeKinds[] = {StoredKind::U8, StoredKind::U16, StoredKind::I16,
                                          StoredKind::F32};

size_t kindSize(StoredKind kind);
const char* kindName(StoredKind kind);  ///< "u8", ... "f64"
/// The VoxelType a reader should deliver for `kind`.
VoxelType deliveredKind(StoredKind kind);

/// The known volume's default size: uneven, and more than one plane on every axis.
inline constexpr glm::ivec3 kKnownDims{19, 13, 7};

/// Value of voxel (x,y,z) of the known volume stored as `kind`: (x + 3y + 7z) % 251 for u8,
/// values above 255 for u16, negative ones for i16, fractions for f32/f64.
double knownValue(StoredKind kind, int x, int y, int z);
/// The voxels as a reader must deliver them (x fastest).
std::vector<float> knownValues(StoredKind kind, glm::ivec3 dims);
/// The voxels' bytes in the given byte order.
std::string knownBytes(StoredKind kind, glm::ivec3 dims, bool bigEndian);

/// Folder for this test's files: $BRICKRAY_TEST_OUT (or the gtest temp folder) /readers/NAME,
/// emptied and created.
std::string testFolder();
void writeFile(const std::string& path, const std::string& bytes);
std::string readFile(const std::string& path);
void writeGzip(const std::string& path, const std::string& bytes);
std::string gzipBytes(const std::string& bytes);
std::string zlibBytes(const std::string& bytes);

/// Reads the whole source in one call, one plane at a time and in uneven slabs (2, 3, 1, ...),
/// and checks each result voxel by voxel against `expected`.
void expectSlabsEqual(VolumeSource& source, const std::vector<float>& expected);
/// Bricks the source into a .brk file (B = 8) and checks that level 0 read back equals
/// `expected` voxel for voxel: the round trip of every reader through the bricking tool.
/// expectSlabsEqual() ends with it.
void expectBrickRoundTrip(VolumeSource& source, const std::vector<float>& expected);

/// Writes a NIfTI file (version 1 or 2, either byte order, gzip when the name ends in .gz)
/// holding `data` with the given header fields; vox_offset 352 / 544.
struct NiftiSpec {
    int version = 1;
    bool bigEndian = false;
    int datatype = 2;
    glm::ivec3 dims = kKnownDims;
    glm::dvec3 pixdim{1.0};
    float slope = 0.0f, intercept = 0.0f;
    int qformCode = 0, sformCode = 0;
    glm::dvec3 qoffset{0.0};
    glm::dvec3 quatern{0.0};  ///< quatern_b, c, d
    double qfac = 0.0;        ///< pixdim[0]: -1 flips the qform's k axis
    glm::dvec3 srowTranslation{0.0};
    /// The sform's 3x3 part by columns (the index axes in world); unset: pixdim on the diagonal.
    std::optional<glm::dmat3> sformAxes;
};
void writeNifti(const std::string& path, const NiftiSpec& spec, const std::string& data);
/// The NIfTI datatype code of a kind.
int niftiDatatype(StoredKind kind);

}  // namespace brickray::test
