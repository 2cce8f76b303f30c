// The pre-check of OpenVDB files (bricking/src/readers/vdb_check.h): files OpenVDB writes pass it
// and read as OpenVDB reads them, in every compression, value type, storage and layout brickray
// meets; every length and count field the check walks, made huge, and every truncation of a
// valid file, end in a one-line IoError naming the file, with the peak memory far below the
// 256 MiB a bad input under 1 MiB may cost (issue 15).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "readers/vdb_check.h"
#include "test_util.h"
#include "vdb_test_grids.h"

namespace brickray {
namespace {

std::string outPath(const std::string& name) {
    std::string dir = test::outputDir() + "/vdb_check";
    std::filesystem::create_directories(dir);
    return dir + "/" + name;
}

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Under AddressSanitizer the quarantine keeps freed blocks (256 MiB by default), so the peak
// after many opens says nothing about one open; there the fuzz build's -malloc_limit_mb=256 checks
// every allocation instead.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kPeakMemoryIsMeaningful = false;
#else
constexpr bool kPeakMemoryIsMeaningful = true;
#endif

size_t peakResidentBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return size_t(usage.ru_maxrss) * 1024;
}

// A grid of every kind of node: leaves with active and inactive voxels of one, two and many
// inactive values (each of readCompressedValues' metadata cases), tiles in the internal nodes,
// a root tile (inactive, so that the active box stays small).
template <typename GridT>
typename GridT::Ptr makeGrid(const std::string& name, double background = 0.5) {
    using V = typename GridT::ValueType;
    auto grid = GridT::create(V(background));
    grid->setName(name);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.25));
    auto& tree = grid->tree();
    for (int i = 0; i < 20; ++i) tree.setValueOn(openvdb::Coord(i, 2 * i % 7, i % 5), V(i + 1));
    tree.setValueOff(openvdb::Coord(3, 0, 0), V(-background));  // one inactive value
    tree.setValueOff(openvdb::Coord(40, 1, 1), V(7));           // two inactive values
    tree.setValueOff(openvdb::Coord(41, 1, 1), V(-background));
    for (int i = 0; i < 5; ++i) tree.setValueOff(openvdb::Coord(80 + i, 9, 9), V(10 + i));
    tree.addTile(1, openvdb::Coord(128, 0, 0), V(3), true);     // a 8^3 tile in a lower node
    tree.addTile(2, openvdb::Coord(0, 1024, 0), V(-2), false);  // a 128^3 tile, inactive
    tree.addTile(3, openvdb::Coord(4096, 0, 0), V(4), false);   // a root tile, inactive
    return grid;
}

void writeFile(const std::string& path, const openvdb::GridCPtrVec& grids, uint32_t compression,
               const openvdb::MetaMap& meta = {}) {
    openvdb::io::File file(path);
    file.setCompression(compression);
    file.write(grids, meta);
    file.close();
}

// Every voxel of the source equals OpenVDB's own read of the grid (read without the check).
template <typename GridT>
void expectReadsAsOpenVdb(const std::string& path, const std::string& gridName) {
    openvdb::io::File file(path);
    file.open(false);
    auto expected = openvdb::gridPtrCast<GridT>(file.readGrid(gridName));
    file.close();
    ASSERT_TRUE(expected) << path;
    ReaderOptions options;
    options.grid = gridName;
    std::unique_ptr<VolumeSource> source = openVolumeSource(path, options);
    VolumeDesc desc = source->desc();
    openvdb::CoordBBox box = expected->evalActiveVoxelBoundingBox();
    ASSERT_EQ(desc.dims.x, box.dim().x());
    size_t plane = size_t(desc.dims.x) * size_t(desc.dims.y);
    std::vector<float> values(plane);
    std::vector<uint8_t> active(plane);
    for (int z = 0; z < desc.dims.z; ++z) {
        source->readSlab(z, 1, values.data(), active.data());
        for (int y = 0; y < desc.dims.y; ++y)
            for (int x = 0; x < desc.dims.x; ++x) {
                openvdb::Coord c = box.min().offsetBy(x, y, z);
                size_t i = size_t(y) * size_t(desc.dims.x) + size_t(x);
                ASSERT_EQ(values[i], float(expected->tree().getValue(c))) << path << " " << c;
                ASSERT_EQ(active[i] != 0, expected->tree().isValueOn(c)) << path << " " << c;
            }
    }
}

class VdbCheck : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

TEST_F(VdbCheck, EveryCompressionPassesAndReadsAsOpenVdb) {
    const uint32_t zip = openvdb::io::COMPRESS_ZIP, mask = openvdb::io::COMPRESS_ACTIVE_MASK,
                   blosc = openvdb::io::COMPRESS_BLOSC;
    for (uint32_t compression : {0u, zip, mask, zip | mask, blosc, blosc | mask}) {
        std::string path = outPath("float-" + std::to_string(compression) + ".vdb");
        writeFile(path, {makeGrid<openvdb::FloatGrid>("density")}, compression);
        expectReadsAsOpenVdb<openvdb::FloatGrid>(path, "density");
    }
}

TEST_F(VdbCheck, DoubleAndInt32PassAndReadAsOpenVdb) {
    std::string path = outPath("double-int.vdb");
    writeFile(path, {makeGrid<openvdb::DoubleGrid>("d"), makeGrid<openvdb::Int32Grid>("i", 2)},
              openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
    expectReadsAsOpenVdb<openvdb::DoubleGrid>(path, "d");
    expectReadsAsOpenVdb<openvdb::Int32Grid>(path, "i");
}

TEST_F(VdbCheck, HalfFloatStoragePassesAndReadsAsOpenVdb) {
    for (uint32_t compression :
         {0u, uint32_t(openvdb::io::COMPRESS_ACTIVE_MASK), uint32_t(openvdb::io::COMPRESS_BLOSC)}) {
        auto f = makeGrid<openvdb::FloatGrid>("f");
        auto d = makeGrid<openvdb::DoubleGrid>("d");
        auto i = makeGrid<openvdb::Int32Grid>("i", 1);
        f->setSaveFloatAsHalf(true), d->setSaveFloatAsHalf(true), i->setSaveFloatAsHalf(true);
        std::string path = outPath("half-" + std::to_string(compression) + ".vdb");
        writeFile(path, {f, d, i}, compression);
        expectReadsAsOpenVdb<openvdb::FloatGrid>(path, "f");
        expectReadsAsOpenVdb<openvdb::DoubleGrid>(path, "d");
        expectReadsAsOpenVdb<openvdb::Int32Grid>(path, "i");
    }
}

TEST_F(VdbCheck, LevelSetPassesAndReadsAsOpenVdb) {
    std::string path = outPath("levelset.vdb");
    test::writePlatonicLevelSet(path, "surface", 8, 2.0f, {0.5f, 0.0f, -0.25f}, 0.1f, 3.0f);
    expectReadsAsOpenVdb<openvdb::FloatGrid>(path, "surface");
}

// Grids the reader does not read (vec3s, bool) open beside one it reads; an instance (a grid
// sharing another's tree) reads its parent's tree; affine and frustum transforms are walked.
TEST_F(VdbCheck, SeveralGridsInstancesAndTransforms) {
    auto vectors = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    vectors->setName("velocity");
    vectors->tree().setValueOn(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1, 2, 3));
    auto mask = openvdb::BoolGrid::create(false);
    mask->setName("mask");
    mask->tree().setValueOn(openvdb::Coord(5, 5, 5), true);
    auto density = makeGrid<openvdb::FloatGrid>("density");
    auto instance = density->copyGrid();  // shares the tree: written as an instance
    instance->setName("density_copy");
    openvdb::math::Mat4d rotation = openvdb::math::Mat4d::identity();
    rotation.preRotate(openvdb::math::Z_AXIS, 0.3);
    instance->setTransform(openvdb::math::Transform::createLinearTransform(rotation));
    auto frustum = makeGrid<openvdb::FloatGrid>("frustum");
    frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(100)), 0.5, 2.0, 1.0));
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("brickray tests"));
    meta.insertMeta("answer", openvdb::Int64Metadata(42));
    std::string path = outPath("several.vdb");
    writeFile(path, {vectors, mask, density, instance, frustum}, openvdb::io::COMPRESS_BLOSC, meta);
    expectReadsAsOpenVdb<openvdb::FloatGrid>(path, "density");
    expectReadsAsOpenVdb<openvdb::FloatGrid>(path, "density_copy");
    expectReadsAsOpenVdb<openvdb::FloatGrid>(path, "frustum");
    EXPECT_NO_THROW(openVolumeSource(path));  // the first float grid by name
}

// io::Stream writes no grid offsets: io::File::open reads every grid inline, and so does the
// check. A stream with a grid whose tree the check cannot walk is refused by name.
TEST_F(VdbCheck, StreamFilesAreWalkedInline) {
    std::string path = outPath("stream.vdb");
    {
        std::ofstream out(path, std::ios::binary);
        openvdb::io::Stream(out).write(
            {makeGrid<openvdb::FloatGrid>("a"), makeGrid<openvdb::DoubleGrid>("b")});
    }
    expectReadsAsOpenVdb<openvdb::FloatGrid>(path, "a");
    expectReadsAsOpenVdb<openvdb::DoubleGrid>(path, "b");

    auto vectors = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    vectors->tree().setValueOn(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1, 2, 3));
    std::string mixed = outPath("stream-vec3s.vdb");
    {
        std::ofstream out(mixed, std::ios::binary);
        openvdb::io::Stream(out).write({makeGrid<openvdb::FloatGrid>("a"), vectors});
    }
    try {
        openVolumeSource(mixed);
        ADD_FAILURE() << "accepted";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("without grid offsets"), std::string::npos)
            << e.what();
    }
}

// `open()` must throw an IoError of one line that names `path`, nothing else.
void expectOneLineIoError(const std::string& path, const std::string& label) {
    try {
        openVolumeSource(path);
        ADD_FAILURE() << label << ": accepted";
    } catch (const IoError& e) {
        std::string message = e.what();
        EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << label << ": " << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << label << ": " << message;
    }
}

// A small file with file metadata, two grids (one not read), zip and mask compression.
std::string smallValidFile(uint32_t compression, const std::string& name) {
    auto vectors = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    vectors->setName("velocity");
    vectors->tree().setValueOn(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1, 2, 3));
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("brickray"));
    std::string path = outPath(name);
    writeFile(path, {makeGrid<openvdb::FloatGrid>("density"), vectors}, compression, meta);
    return path;
}

std::vector<readers::VdbField> lengthFields(const std::string& path, const std::string& grid) {
    std::vector<readers::VdbField> fields;
    readers::VdbLayout layout = readers::checkVdbFile(path, &fields);
    readers::checkVdbGrid(path, layout, grid, &fields);
    return fields;
}

void putField(std::string& bytes, const readers::VdbField& field, uint64_t value) {
    std::memcpy(bytes.data() + field.offset, &value, field.bytes);  // little-endian
}

TEST_F(VdbCheck, EveryHugeLengthOrCountIsAnIoError) {
    for (uint32_t compression :
         {uint32_t(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK),
          uint32_t(openvdb::io::COMPRESS_BLOSC), 0u}) {
        std::string valid = smallValidFile(compression, "small.vdb");
        std::vector<readers::VdbField> fields = lengthFields(valid, "density");
        ASSERT_GT(fields.size(), 20u);
        const std::string original = readBytes(valid);
        const std::string path = outPath("huge-field.vdb");
        const size_t peakBefore = peakResidentBytes();
        for (const readers::VdbField& field : fields) {
            const uint64_t huge[] = {0x7fffffffu, 0xffffffffu, 0x80000000u,
                                     field.bytes == 8 ? uint64_t(INT64_MIN) : 0x7ffffff0u,
                                     field.bytes == 8 ? ~uint64_t(0) : 0x10000u};
            for (uint64_t value : huge) {
                if (field.allOnesMeansNone && value == 0xffffffffu) continue;
                std::string bytes = original;
                putField(bytes, field, value);
                writeBytes(path, bytes);
                expectOneLineIoError(path, "field at byte " + std::to_string(field.offset) +
                                               " set to " + std::to_string(value));
            }
        }
        if (kPeakMemoryIsMeaningful) {
            EXPECT_LT(peakResidentBytes() - peakBefore, size_t(256) << 20);
        }
    }
}

// Every prefix of a small valid file (a stride of them past the header) is refused.
TEST_F(VdbCheck, EveryTruncationIsAnIoError) {
    std::string valid = smallValidFile(
        openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK, "truncate.vdb");
    const std::string original = readBytes(valid);
    const std::string path = outPath("truncated.vdb");
    const size_t stride = test::quick() ? 7 : 1;
    const size_t peakBefore = peakResidentBytes();
    for (size_t length = 0; length < original.size(); length += (length < 200 ? 1 : stride)) {
        writeBytes(path, original.substr(0, length));
        if (length < 8) continue;  // too short to be told a VDB file by its content
        expectOneLineIoError(path, "first " + std::to_string(length) + " bytes");
    }
    if (kPeakMemoryIsMeaningful) {
        EXPECT_LT(peakResidentBytes() - peakBefore, size_t(256) << 20);
    }
}

// The check costs a fraction of the read: both are timed on a level set of 9 MB, or on the
// file $BRICKRAY_VDB_TIMING_FILE names (printed, not asserted; docs/RELIABILITY.md has the
// figures on real files).
TEST_F(VdbCheck, CostsAFractionOfTheRead) {
    std::string path = outPath("timing.vdb");
    if (const char* file = std::getenv("BRICKRAY_VDB_TIMING_FILE"))
        path = file;
    else
        test::writePlatonicLevelSet(path, "surface", 12, 4.0f, {0.0f, 0.0f, 0.0f}, 0.02f, 3.0f);
    auto start = std::chrono::steady_clock::now();
    readers::VdbLayout layout = readers::checkVdbFile(path);
    for (const readers::VdbGridEntry& grid : layout.grids)
        if (grid.type == "Tree_float_5_4_3") {
            readers::checkVdbGrid(path, layout, grid.gridName);
            break;
        }
    double checkSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    start = std::chrono::steady_clock::now();
    std::unique_ptr<VolumeSource> source = openVolumeSource(path);
    double openSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %ju bytes, check %.4f s, open (check included) %.4f s\n", path.c_str(),
                uintmax_t(std::filesystem::file_size(path)), checkSeconds, openSeconds);
}

// Two active voxels 2^31 apart: the box's width does not fit an int. The reader refuses it
// by name instead of overflowing openvdb::CoordBBox::dim().
TEST_F(VdbCheck, AnActiveBoxWiderThanAnIntIsRefused) {
    std::string path = outPath("wide.vdb");
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("wide");
    grid->tree().setValueOn({-(1 << 30), 0, 0}, 1.0f);
    grid->tree().setValueOn({(1 << 30), 0, 0}, 2.0f);
    openvdb::io::File(path).write({grid});
    try {
        openVolumeSource(path);
        ADD_FAILURE() << "a box 2^31 + 1 voxels wide was accepted";
    } catch (const IoError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_NE(what.find("2147483649x1x1"), std::string::npos) << what;
    }
    // 2^30 apart fits, and reads as a sparse volume of that width.
    grid->tree().setValueOff({(1 << 30), 0, 0}, 0.0f);
    grid->tree().setValueOn({(1 << 29), 0, 0}, 2.0f);
    openvdb::io::File(path).write({grid});
    EXPECT_EQ(openVolumeSource(path)->desc().dims, glm::ivec3((1 << 29) + (1 << 30) + 1, 1, 1));
}

}  // namespace
}  // namespace brickray
