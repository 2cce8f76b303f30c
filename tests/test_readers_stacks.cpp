// TIFF stacks (folders and multi-page files, written here with OpenImageIO), sparse OpenVDB
// grids (written here with OpenVDB) and generator specs, read through openVolumeSource.
#include <array>
#include <filesystem>
#include <map>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <brickray/bricking/generators.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "reader_test_files.h"
#include "vdb_test_grids.h"

namespace brickray::test {
namespace {

OIIO::TypeDesc oiioType(StoredKind kind) {
    switch (kind) {
        case StoredKind::U8:
            return OIIO::TypeDesc::UINT8;
        case StoredKind::U16:
            return OIIO::TypeDesc::UINT16;
        case StoredKind::I16:
            return OIIO::TypeDesc::INT16;
        default:
            return OIIO::TypeDesc::FLOAT;
    }
}

/// Writes planes [z0, z0 + count) of the known volume (size width x height) as TIFF pages.
void writeTiff(const std::string& path, StoredKind kind, glm::ivec3 dims, int z0, int count) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(dims.x, dims.y, 1, oiioType(kind));
    std::vector<OIIO::ImageSpec> specs(size_t(count), spec);
    ASSERT_TRUE(out->open(path, count, specs.data())) << out->geterror();
    size_t planeBytes = size_t(dims.x) * size_t(dims.y) * kindSize(kind);
    std::string bytes = knownBytes(kind, dims, false);
    for (int i = 0; i < count; ++i) {
        if (i > 0) {
            ASSERT_TRUE(out->open(path, spec, OIIO::ImageOutput::AppendSubimage));
        }
        ASSERT_TRUE(out->write_image(oiioType(kind), bytes.data() + size_t(z0 + i) * planeBytes))
            << out->geterror();
    }
    out->close();
}

/// A folder of one-plane TIFFs named slice_0.tif ... so that string order is not z order.
std::string writeSliceFolder(const std::string& folder, StoredKind kind, glm::ivec3 dims) {
    std::string stack = folder + "/stack_" + kindName(kind);
    std::filesystem::create_directories(stack);
    for (int z = 0; z < dims.z; ++z)
        writeTiff(stack + "/slice_" + std::to_string(z) + ".tif", kind, dims, z, 1);
    writeFile(stack + "/notes.txt", "not a slice");
    return stack;
}

TEST(Readers, TiffFolderInNaturalOrderEveryType) {
    std::string folder = testFolder();
    glm::ivec3 dims(19, 13, 12);  // slice_10 and slice_11 sort after slice_2 only naturally
    for (StoredKind kind : kNativeKinds) {
        std::string stack = writeSliceFolder(folder, kind, dims);
        auto source = openVolumeSource(stack);
        EXPECT_EQ(source->desc().dims, dims);
        EXPECT_EQ(source->desc().type, deliveredKind(kind));
        expectSlabsEqual(*source, knownValues(kind, dims));
    }
}

TEST(Readers, TiffMultiPageEveryType) {
    std::string folder = testFolder();
    for (StoredKind kind : kNativeKinds) {
        std::string path = folder + "/pages_" + kindName(kind) + ".tiff";
        writeTiff(path, kind, kKnownDims, 0, kKnownDims.z);
        auto source = openVolumeSource(path);
        EXPECT_EQ(source->desc().dims, kKnownDims);
        EXPECT_EQ(source->desc().type, deliveredKind(kind));
        expectSlabsEqual(*source, knownValues(kind, kKnownDims));
    }
    std::string single = folder + "/single.tif";
    writeTiff(single, StoredKind::U8, glm::ivec3(1, 1, 1), 0, 1);
    expectSlabsEqual(*openVolumeSource(single), knownValues(StoredKind::U8, glm::ivec3(1)));
}

TEST(Readers, TiffMismatchedSliceSizeNamesTheSlice) {
    std::string folder = testFolder();
    std::string stack = writeSliceFolder(folder, StoredKind::U8, kKnownDims);
    std::string odd = stack + "/slice_3.tif";
    writeTiff(odd, StoredKind::U8, glm::ivec3(20, 13, 1), 0, 1);
    try {
        openVolumeSource(stack);
        ADD_FAILURE() << "no exception";
    } catch (const IoError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(odd), std::string::npos) << what;
        EXPECT_NE(what.find("20x13"), std::string::npos) << what;
        EXPECT_NE(what.find("19x13"), std::string::npos) << what;
    }
}

TEST(Readers, TiffMultiPageMismatchNamesThePage) {
    std::string path = testFolder() + "/odd_pages.tif";
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    std::vector<OIIO::ImageSpec> specs = {OIIO::ImageSpec(19, 13, 1, OIIO::TypeDesc::UINT8),
                                          OIIO::ImageSpec(19, 11, 1, OIIO::TypeDesc::UINT8)};
    std::vector<uint8_t> pixels(19 * 13, 7);
    ASSERT_TRUE(out->open(path, int(specs.size()), specs.data())) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
    ASSERT_TRUE(out->open(path, specs[1], OIIO::ImageOutput::AppendSubimage));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
    out->close();
    try {
        openVolumeSource(path);
        ADD_FAILURE() << "no exception";
    } catch (const IoError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(path + " page 1"), std::string::npos) << what;
        EXPECT_NE(what.find("19x11"), std::string::npos) << what;
        EXPECT_NE(what.find("19x13"), std::string::npos) << what;
    }
}

// ---- OpenVDB --------------------------------------------------------------------------------

/// A sparse grid: scattered active voxels (one negative, one far corner), one active 8^3
/// tile, and one inactive voxel holding a value that is not the background.
test::VdbGrid sparseGrid(test::VdbType type, const std::string& name) {
    test::VdbGrid grid{name, type, -3.0, 0.25, {}};
    grid.on({-5, 2, 7}, 11).on({9, -4, 20}, -250);
    grid.on({3, 3, 3}, 0);  // active and equal to nothing special
    grid.on({12, 10, 1}, 77);
    // Inactive but not the background: reads as its value (a level set's interior is an
    // inactive -background), with an inactive flag.
    grid.off({4, 4, 4}, 555);
    grid.tile(1, {16, 0, 8}, 42, true);
    return grid;
}

/// The expected dense contents of makeSparseGrid over its active bbox.
std::map<std::array<int, 3>, float> expectedActive() {
    std::map<std::array<int, 3>, float> active = {
        {{-5, 2, 7}, 11.f}, {{9, -4, 20}, -250.f}, {{3, 3, 3}, 0.f}, {{12, 10, 1}, 77.f}};
    for (int z = 8; z < 16; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 16; x < 24; ++x) active[{x, y, z}] = 42.f;
    return active;
}

void checkSparseGrid(test::VdbType type, const std::string& folder, const std::string& typeName) {
    SCOPED_TRACE(typeName);
    std::string path = folder + "/" + typeName + ".vdb";
    test::writeVdb(path, {sparseGrid(test::VdbType::Bool, "mask"), sparseGrid(type, "density")});

    auto source = openVolumeSource(path);
    VolumeDesc desc = source->desc();
    EXPECT_TRUE(source->sparse());
    // Active bbox: x -5..23, y -4..10, z 1..20.
    EXPECT_EQ(desc.dims, glm::ivec3(29, 15, 20));
    EXPECT_EQ(desc.type, VoxelType::F32);
    EXPECT_EQ(desc.spacing, glm::dvec3(0.25));
    EXPECT_EQ(desc.origin, glm::dvec3(-5 * 0.25, -4 * 0.25, 0.25) - 0.125);
    EXPECT_NE(desc.source.find("density"), std::string::npos) << desc.source;

    auto active = expectedActive();
    std::vector<float> values(desc.voxelCount());
    std::vector<uint8_t> mask(desc.voxelCount());
    for (int slab : {desc.dims.z, 1, 3}) {
        for (int z = 0; z < desc.dims.z; z += slab) {
            int count = std::min(slab, desc.dims.z - z);
            size_t at = size_t(z) * size_t(desc.dims.x * desc.dims.y);
            source->readSlab(z, count, values.data() + at, mask.data() + at);
        }
        size_t wrong = 0;
        for (size_t i = 0; i < values.size(); ++i) {
            int x = int(i % size_t(desc.dims.x)) - 5;
            int y = int(i / size_t(desc.dims.x) % size_t(desc.dims.y)) - 4;
            int z = int(i / size_t(desc.dims.x * desc.dims.y)) + 1;
            auto it = active.find({x, y, z});
            bool isActive = it != active.end();
            bool inactiveValue = x == 4 && y == 4 && z == 4;
            float want = isActive ? it->second : inactiveValue ? 555.0f : -3.0f;
            if (mask[i] != uint8_t(isActive) || values[i] != want) ++wrong;
        }
        EXPECT_EQ(wrong, 0u) << "slabs of " << slab;
    }
}

TEST(Readers, VdbSparseGridsOfEveryType) {
    std::string folder = testFolder();
    checkSparseGrid(test::VdbType::Float, folder, "float");
    checkSparseGrid(test::VdbType::Double, folder, "double");
    checkSparseGrid(test::VdbType::Int32, folder, "int32");
}

TEST(Readers, VdbGridSelection) {
    std::string folder = testFolder();
    std::string path = folder + "/two.vdb";
    test::VdbGrid small{"small", test::VdbType::Float, 0.0, 1.0, {}};
    small.on({0, 0, 0}, 1);
    test::writeVdb(path, {sparseGrid(test::VdbType::Bool, "mask"),
                          sparseGrid(test::VdbType::Float, "density"), small});
    ReaderOptions options;
    options.grid = "small";
    EXPECT_EQ(openVolumeSource(path, options)->desc().dims, glm::ivec3(1));
    options.grid = "mask";
    EXPECT_THROW(openVolumeSource(path, options), IoError);
    options.grid = "nothing";
    try {
        openVolumeSource(path, options);
        ADD_FAILURE() << "no exception";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("no grid named 'nothing'"), std::string::npos)
            << e.what();
    }
}

// ---- generators ------------------------------------------------------------------------------

TEST(Readers, GeneratorSpecMatchesTheGenerator) {
    auto source = openVolumeSource("gen:sphere:24x20x10");
    auto generator = makeGeneratorFromSpec("gen:sphere:24x20x10");
    EXPECT_EQ(source->desc().dims, glm::ivec3(24, 20, 10));
    EXPECT_FALSE(source->sparse());
    DenseVolume dense = generateDense(*generator);
    expectSlabsEqual(*source, dense.values());
    EXPECT_THROW(openVolumeSource("gen:nonsense"), InputError);
}

}  // namespace
}  // namespace brickray::test
