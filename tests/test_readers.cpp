// Dense readers (raw, NRRD, NIfTI-1/2, MetaImage) against a known volume written here in every
// type, byte order and compression, plus the errors and format detection of openVolumeSource.
// TIFF, OpenVDB and generator sources are in test_readers_stacks.cpp.
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "reader_test_files.h"

namespace brickray::test {
namespace {

const char* nrrdType(StoredKind kind) {
    const char* names[] = {"uchar", "ushort", "short", "float", "double"};
    return names[int(kind)];
}

const char* metType(StoredKind kind) {
    const char* names[] = {"MET_UCHAR", "MET_USHORT", "MET_SHORT", "MET_FLOAT", "MET_DOUBLE"};
    return names[int(kind)];
}

std::string nrrdHeader(StoredKind kind, glm::ivec3 dims, bool bigEndian, const char* encoding,
                       const std::string& extra = "") {
    return "NRRD0004\n# made by test_readers\ntype: " + std::string(nrrdType(kind)) +
           "\ndimension: 3\nsizes: " + std::to_string(dims.x) + " " + std::to_string(dims.y) + " " +
           std::to_string(dims.z) + "\nendian: " + (bigEndian ? "big" : "little") +
           "\nencoding: " + encoding + "\n" + extra;
}

/// Opens `path` and checks its type, dims and every voxel against the known volume.
void expectKnownVolume(const std::string& path, StoredKind kind, glm::ivec3 dims = kKnownDims,
                       const ReaderOptions& options = {}) {
    SCOPED_TRACE(path + " as " + kindName(kind));
    auto source = openVolumeSource(path, options);
    VolumeDesc desc = source->desc();
    EXPECT_EQ(desc.dims, dims);
    EXPECT_EQ(desc.type, deliveredKind(kind));
    EXPECT_FALSE(source->sparse());
    EXPECT_NE(desc.source.find(path), std::string::npos) << desc.source;
    expectSlabsEqual(*source, knownValues(kind, dims));
}

/// Runs `open` and checks that it throws E whose message contains every part.
template <typename E, typename F>
void expectError(F&& open, std::initializer_list<std::string> parts) {
    try {
        open();
        ADD_FAILURE() << "no exception";
    } catch (const E& e) {
        for (const std::string& part : parts)
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
                << "'" << e.what() << "' does not mention '" << part << "'";
    }
}

ReaderOptions rawOptions(StoredKind kind, glm::ivec3 dims, bool bigEndian = false) {
    ReaderOptions options;
    options.dims = dims;
    options.type = kindName(kind);
    options.endian = bigEndian ? "big" : "little";
    return options;
}

TEST(Readers, RawEveryTypeBothByteOrdersWithHeaderSkip) {
    std::string folder = testFolder();
    for (StoredKind kind : kNativeKinds)
        for (bool big : {false, true}) {
            std::string path = folder + "/v_" + kindName(kind) + (big ? "_be" : "_le") + ".raw";
            writeFile(path, std::string(17, 'h') + knownBytes(kind, kKnownDims, big));
            ReaderOptions options = rawOptions(kind, kKnownDims, big);
            options.headerBytes = 17;
            expectKnownVolume(path, kind, kKnownDims, options);
        }
}

TEST(Readers, RawSpacingThinAxesAndOneVoxel) {
    std::string folder = testFolder();
    for (glm::ivec3 dims :
         {glm::ivec3(1, 1, 1), glm::ivec3(19, 1, 7), glm::ivec3(1, 13, 7), glm::ivec3(19, 13, 1)}) {
        std::string path = folder + "/thin.bin";
        writeFile(path, knownBytes(StoredKind::I16, dims, false));
        ReaderOptions options = rawOptions(StoredKind::I16, dims);
        options.spacing = {0.5, 0.25, 2.0};
        expectKnownVolume(path, StoredKind::I16, dims, options);
        EXPECT_EQ(openVolumeSource(path, options)->desc().spacing, glm::dvec3(0.5, 0.25, 2.0));
    }
}

TEST(Readers, RawNominalRanges) {
    std::string folder = testFolder();
    const std::pair<StoredKind, glm::dvec2> cases[] = {{StoredKind::U8, {0, 255}},
                                                       {StoredKind::U16, {0, 65535}},
                                                       {StoredKind::I16, {-32768, 32767}},
                                                       {StoredKind::F32, {0, 1}}};
    for (const auto& [kind, range] : cases) {
        std::string path = folder + "/range.raw";
        writeFile(path, knownBytes(kind, kKnownDims, false));
        VolumeDesc desc = openVolumeSource(path, rawOptions(kind, kKnownDims))->desc();
        EXPECT_EQ(desc.valueMin, range.x) << kindName(kind);
        EXPECT_EQ(desc.valueMax, range.y) << kindName(kind);
    }
}

TEST(Readers, NrrdAttachedRawAndGzipEveryType) {
    std::string folder = testFolder();
    for (StoredKind kind : kAllKinds)
        for (bool big : {false, true}) {
            std::string base = folder + "/" + kindName(kind) + (big ? "_be" : "_le");
            std::string data = knownBytes(kind, kKnownDims, big);
            writeFile(base + ".nrrd", nrrdHeader(kind, kKnownDims, big, "raw") + "\n" + data);
            writeFile(base + "_gz.nrrd",
                      nrrdHeader(kind, kKnownDims, big, "gzip") + "\n" + gzipBytes(data));
            expectKnownVolume(base + ".nrrd", kind);
            expectKnownVolume(base + "_gz.nrrd", kind);
        }
}

TEST(Readers, NrrdDetachedRawAndGzipRelativeToHeader) {
    std::string folder = testFolder();
    std::filesystem::create_directories(folder + "/data");
    std::string data = knownBytes(StoredKind::U16, kKnownDims, true);
    writeFile(folder + "/data/v.raw", data);
    writeFile(folder + "/data/v.raw.gz", gzipBytes(data));
    writeFile(folder + "/raw.nhdr",
              nrrdHeader(StoredKind::U16, kKnownDims, true, "raw", "data file: data/v.raw\n"));
    writeFile(folder + "/gz.nhdr",
              nrrdHeader(StoredKind::U16, kKnownDims, true, "gz", "datafile: data/v.raw.gz\n"));
    expectKnownVolume(folder + "/raw.nhdr", StoredKind::U16);
    expectKnownVolume(folder + "/gz.nhdr", StoredKind::U16);
}

TEST(Readers, NrrdGeometryTypeNamesAndSkips) {
    std::string folder = testFolder();
    std::string data = knownBytes(StoredKind::I16, kKnownDims, false);
    std::string header =
        "NRRD0005\ntype: signed short int\ndimension: 3\nspace: left-posterior-superior\n"
        "sizes: 19 13 7\nspace directions: (0.5,0,0) (0, -2, 0) (0,0,1.5)\n"
        "space origin: (10,20,30)\nendian: little\nencoding: raw\nbyte skip: 5\n"
        "line skip: 2\nkey:=value\n\n";
    writeFile(folder + "/geo.nrrd", header + "one\ntwo\nabcde" + data);
    expectKnownVolume(folder + "/geo.nrrd", StoredKind::I16);
    VolumeDesc desc = openVolumeSource(folder + "/geo.nrrd")->desc();
    EXPECT_EQ(desc.spacing, glm::dvec3(0.5, 2.0, 1.5));
    // y runs along -y in world: the box corner lies half a voxel above the first centre.
    EXPECT_EQ(desc.direction, glm::dmat3(1, 0, 0, 0, -1, 0, 0, 0, 1));
    EXPECT_EQ(desc.origin, glm::dvec3(10 - 0.25, 20 + 1.0, 30 - 0.75));  // box corner

    writeFile(folder + "/sp.nrrd",
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 19 13 7\n"
              "spacings: 0.25 0.5 nan\nencoding: raw\nbyte skip: -1\n\n"
              "padding" +
                  knownBytes(StoredKind::U8, kKnownDims, false));
    expectKnownVolume(folder + "/sp.nrrd", StoredKind::U8);
    EXPECT_EQ(openVolumeSource(folder + "/sp.nrrd")->desc().spacing, glm::dvec3(0.25, 0.5, 1.0));
}

TEST(Readers, Nrrd2DIsOneSlice) {
    std::string folder = testFolder();
    glm::ivec3 dims(19, 13, 1);
    writeFile(folder + "/flat.nrrd",
              "NRRD0004\ntype: float\ndimension: 2\nsizes: 19 13\n"
              "endian: little\nencoding: raw\n\n" +
                  knownBytes(StoredKind::F32, dims, false));
    expectKnownVolume(folder + "/flat.nrrd", StoredKind::F32, dims);
}

TEST(Readers, NiftiVersionsByteOrdersCompressionAndTypes) {
    std::string folder = testFolder();
    for (int version : {1, 2})
        for (bool big : {false, true})
            for (const char* extension : {".nii", ".nii.gz"})
                for (StoredKind kind : kAllKinds) {
                    NiftiSpec spec;
                    spec.version = version, spec.bigEndian = big;
                    spec.datatype = niftiDatatype(kind);
                    std::string path = folder + "/v" + std::to_string(version) +
                                       (big ? "be" : "le") + kindName(kind) + extension;
                    writeNifti(path, spec, knownBytes(kind, kKnownDims, big));
                    expectKnownVolume(path, kind);
                }
}

TEST(Readers, NiftiGeometryOrientationAndThinVolumes) {
    std::string folder = testFolder();
    NiftiSpec spec;
    spec.pixdim = {0.5, 0.75, 2.0};
    spec.qformCode = 1, spec.sformCode = 2;
    spec.qoffset = {1, 2, 3};
    spec.srowTranslation = {-90, -126, -72};
    writeNifti(folder + "/geo.nii", spec, knownBytes(StoredKind::U8, kKnownDims, false));
    VolumeDesc desc = openVolumeSource(folder + "/geo.nii")->desc();
    EXPECT_EQ(desc.spacing, glm::dvec3(0.5, 0.75, 2.0));
    EXPECT_EQ(desc.origin, glm::dvec3(-90.25, -126.375, -73.0));  // sform wins, corner
    EXPECT_NE(desc.source.find("qform_code=1"), std::string::npos) << desc.source;
    EXPECT_NE(desc.source.find("sform_code=2"), std::string::npos) << desc.source;

    spec.sformCode = 0;  // no sform: the qform offset
    writeNifti(folder + "/q.nii", spec, knownBytes(StoredKind::U8, kKnownDims, false));
    EXPECT_EQ(openVolumeSource(folder + "/q.nii")->desc().origin, glm::dvec3(0.75, 1.625, 2.0));

    for (glm::ivec3 dims : {glm::ivec3(1), glm::ivec3(19, 13, 1), glm::ivec3(1, 13, 7)}) {
        spec.dims = dims;
        spec.version = 2;
        writeNifti(folder + "/thin.nii.gz", spec, knownBytes(StoredKind::U8, dims, false));
        expectKnownVolume(folder + "/thin.nii.gz", StoredKind::U8, dims);
    }
}

TEST(Readers, NiftiScalingMakesF32) {
    std::string folder = testFolder();
    NiftiSpec spec;
    spec.datatype = niftiDatatype(StoredKind::I16);
    spec.slope = 0.5f, spec.intercept = -3.0f;
    writeNifti(folder + "/scaled.nii", spec, knownBytes(StoredKind::I16, kKnownDims, false));
    auto source = openVolumeSource(folder + "/scaled.nii");
    EXPECT_EQ(source->desc().type, VoxelType::F32);
    std::vector<float> expected = knownValues(StoredKind::I16, kKnownDims);
    for (float& v : expected) v = float(double(v) * 0.5 - 3.0);
    expectSlabsEqual(*source, expected);

    spec.slope = 1.0f, spec.intercept = 0.0f;  // identity scaling keeps the stored type
    writeNifti(folder + "/identity.nii", spec, knownBytes(StoredKind::I16, kKnownDims, false));
    expectKnownVolume(folder + "/identity.nii", StoredKind::I16);
}

std::string metaHeader(StoredKind kind, bool msb, const std::string& extra,
                       const std::string& dataFile) {
    return "ObjectType = Image\nNDims = 3\nDimSize = 19 13 7\nElementType = " +
           std::string(metType(kind)) + "\nBinaryDataByteOrderMSB = " + (msb ? "True" : "False") +
           "\n" + extra + "ElementDataFile = " + dataFile + "\n";
}

TEST(Readers, MetaImageDetachedLocalAndCompressedEveryType) {
    std::string folder = testFolder();
    for (StoredKind kind : kAllKinds)
        for (bool msb : {false, true}) {
            std::string base = folder + "/" + kindName(kind) + (msb ? "_msb" : "_lsb");
            std::string data = knownBytes(kind, kKnownDims, msb);
            std::string name = std::string(kindName(kind)) + (msb ? "_msb" : "_lsb") + ".raw";
            writeFile(base + ".raw", "skipme" + data);
            writeFile(base + ".mhd", metaHeader(kind, msb, "HeaderSize = 6\n", name));
            writeFile(base + ".mha", metaHeader(kind, msb, "", "LOCAL") + data);
            writeFile(base + "_z.mha",
                      metaHeader(kind, msb, "CompressedData = True\n", "LOCAL") + zlibBytes(data));
            for (const char* suffix : {".mhd", ".mha", "_z.mha"})
                expectKnownVolume(base + suffix, kind);
        }
}

TEST(Readers, MetaImageGeometry) {
    std::string folder = testFolder();
    writeFile(folder + "/g.mha",
              metaHeader(StoredKind::U8, false,
                         "ElementSpacing = 0.5 1 2\nOffset = 1 2 3\nElementByteOrderMSB = False\n",
                         "LOCAL") +
                  knownBytes(StoredKind::U8, kKnownDims, false));
    VolumeDesc desc = openVolumeSource(folder + "/g.mha")->desc();
    EXPECT_EQ(desc.spacing, glm::dvec3(0.5, 1.0, 2.0));
    EXPECT_EQ(desc.origin, glm::dvec3(0.75, 1.5, 2.0));
}

TEST(Readers, DetectionByContentIgnoresMisleadingNames) {
    std::string folder = testFolder();
    std::string data = knownBytes(StoredKind::U8, kKnownDims, false);
    writeFile(folder + "/nrrd.dat",
              nrrdHeader(StoredKind::U8, kKnownDims, false, "raw") + "\n" + data);
    writeNifti(folder + "/nifti.bin", NiftiSpec{}, data);
    writeNifti(folder + "/nifti_gz.bin.gz", NiftiSpec{}, data);
    writeFile(folder + "/meta.txt", metaHeader(StoredKind::U8, false, "", "LOCAL") + data);
    for (const char* name : {"/nrrd.dat", "/nifti.bin", "/nifti_gz.bin.gz", "/meta.txt"})
        expectKnownVolume(folder + name, StoredKind::U8);
    ReaderOptions forced;
    forced.format = "nifti";
    expectError<IoError>([&] { openVolumeSource(folder + "/nrrd.dat", forced); },
                         {"nrrd.dat", "not a NIfTI file"});
}

// ---- bad input ----------------------------------------------------------------------------

TEST(Readers, MissingFileNamesThePath) {
    std::string path = testFolder() + "/does_not_exist.nii";
    expectError<IoError>([&] { openVolumeSource(path); }, {path, "no such file"});
    ReaderOptions raw = rawOptions(StoredKind::U8, kKnownDims);
    expectError<IoError>([&] { openVolumeSource(path, raw); }, {path, "no such file"});
}

TEST(Readers, RawShortFileStatesExpectedAndActualBytes) {
    std::string path = testFolder() + "/short.raw";
    writeFile(path, std::string(1000, 'x'));
    expectError<IoError>([&] { openVolumeSource(path, rawOptions(StoredKind::U16, kKnownDims)); },
                         {path, "too short", "expected 3458", "got 1000"});
}

TEST(Readers, RawBadOptions) {
    std::string path = testFolder() + "/v.raw";
    writeFile(path, knownBytes(StoredKind::U8, kKnownDims, false));
    expectError<InputError>(
        [&] { openVolumeSource(path, rawOptions(StoredKind::U8, glm::ivec3(19, 0, 7))); },
        {path, "--dims X,Y,Z required"});
    ReaderOptions noDims;
    noDims.type = "u8";
    expectError<InputError>([&] { openVolumeSource(path, noDims); },
                            {path, "--dims X,Y,Z required"});
    expectError<InputError>([&] { openVolumeSource(path); }, {path, "--dims X,Y,Z required"});
    ReaderOptions badType = rawOptions(StoredKind::U8, kKnownDims);
    badType.type = "u12";
    expectError<InputError>([&] { openVolumeSource(path, badType); },
                            {path, "unknown raw type 'u12'"});
}

TEST(Readers, NrrdUnsupportedEncodingAndType) {
    std::string folder = testFolder();
    std::string data = knownBytes(StoredKind::U8, kKnownDims, false);
    writeFile(folder + "/bz.nrrd",
              nrrdHeader(StoredKind::U8, kKnownDims, false, "bzip2") + "\n" + data);
    expectError<IoError>([&] { openVolumeSource(folder + "/bz.nrrd"); },
                         {"bz.nrrd", "unsupported NRRD encoding 'bzip2'"});
    writeFile(folder + "/i8.nrrd",
              "NRRD0004\ntype: int8\ndimension: 3\nsizes: 19 13 7\n"
              "encoding: raw\n\n" +
                  data);
    expectError<IoError>([&] { openVolumeSource(folder + "/i8.nrrd"); },
                         {"i8.nrrd", "unsupported type int8"});
}

TEST(Readers, TruncatedNiftiGzThrowsWhenRead) {
    std::string folder = testFolder();
    writeNifti(folder + "/whole.nii.gz", NiftiSpec{},
               knownBytes(StoredKind::F32, kKnownDims, false));
    std::string whole = readFile(folder + "/whole.nii.gz");
    std::string path = folder + "/half.nii.gz";
    writeFile(path, whole.substr(0, whole.size() / 2));
    auto source = openVolumeSource(path);
    std::vector<float> values(source->desc().voxelCount());
    expectError<IoError>([&] { source->readSlab(0, kKnownDims.z, values.data(), nullptr); },
                         {path, "truncated"});
}

TEST(Readers, NiftiUnsupportedDatatypeAndPairs) {
    std::string folder = testFolder();
    NiftiSpec spec;
    spec.datatype = 256;
    writeNifti(folder + "/i8.nii", spec, knownBytes(StoredKind::U8, kKnownDims, false));
    expectError<IoError>([&] { openVolumeSource(folder + "/i8.nii"); },
                         {"i8.nii", "unsupported type int8"});
}

TEST(Readers, UndetectableFormat) {
    std::string path = testFolder() + "/mystery.xyz";
    writeFile(path, "just some bytes that are no known format");
    expectError<IoError>([&] { openVolumeSource(path); },
                         {path, "cannot tell the format", "--format", "--dims/--type"});
    ReaderOptions bad;
    bad.format = "jpeg";
    expectError<InputError>([&] { openVolumeSource(path, bad); }, {path, "unknown format 'jpeg'"});
}

// ---- real data (scripts/fetch_data.sh) -----------------------------------------------------

std::string dataCache() {
    const char* env = std::getenv("BRICKRAY_DATA_CACHE");
    return env && *env ? env : std::string(BRICKRAY_SOURCE_DIR) + "/data-cache";
}

TEST(Readers, RealMriHead) {
    std::string path = dataCache() + "/ch2better.nii.gz";
    if (!std::filesystem::exists(path))
        GTEST_SKIP() << path << " is absent: run scripts/fetch_data.sh";
    auto source = openVolumeSource(path);
    VolumeDesc desc = source->desc();
    EXPECT_EQ(desc.dims, glm::ivec3(301, 370, 316));
    EXPECT_EQ(desc.type, VoxelType::U8);
    EXPECT_NEAR(desc.spacing.x, 0.5, 1e-6);
    EXPECT_NEAR(desc.spacing.y, 0.5, 1e-6);
    EXPECT_NEAR(desc.spacing.z, 0.5, 1e-6);
    // The whole head in 32-plane slabs: background is exactly 0, the head is not.
    std::vector<float> slab(size_t(301) * 370 * 32);
    size_t nonZero = 0;
    for (int z = 0; z < desc.dims.z; z += 32) {
        int count = std::min(32, desc.dims.z - z);
        source->readSlab(z, count, slab.data(), nullptr);
        for (size_t i = 0; i < size_t(301) * 370 * size_t(count); ++i) nonZero += slab[i] != 0.0f;
    }
    EXPECT_GT(nonZero, desc.voxelCount() / 10);
    EXPECT_LT(nonZero, desc.voxelCount());
}

TEST(Readers, RealStentCt) {
    std::string path = dataCache() + "/stent_128x128x256_i16.raw";
    if (!std::filesystem::exists(path))
        GTEST_SKIP() << path << " is absent: run scripts/fetch_data.sh";
    auto source = openVolumeSource(path, rawOptions(StoredKind::I16, glm::ivec3(128, 128, 256)));
    std::vector<float> values(source->desc().voxelCount());
    source->readSlab(0, 256, values.data(), nullptr);
    auto [low, high] = std::minmax_element(values.begin(), values.end());
    EXPECT_GE(*low, 0.0f);
    EXPECT_LE(*high, 2100.0f);
    EXPECT_GT(*high, 1000.0f);
    // The detached NRRD header fetch_data.sh writes beside it reads the same voxels.
    std::string header = dataCache() + "/stent_128x128x256_i16.nhdr";
    if (!std::filesystem::exists(header))
        GTEST_SKIP() << header << " is absent: run scripts/fetch_data.sh";
    auto nrrd = openVolumeSource(header);
    ASSERT_EQ(nrrd->desc().dims, glm::ivec3(128, 128, 256));
    std::vector<float> fromHeader(values.size());
    nrrd->readSlab(0, 256, fromHeader.data(), nullptr);
    EXPECT_EQ(fromHeader, values);
}

// ---- channels ----------------------------------------------------------------------------

/// The known volume as `channels` interleaved u16 channels, channel c offset by 1000 c
/// (modulo 2^16), and what a reader must deliver for channel c.
std::string channelBytes(int channels) {
    std::string bytes;
    for (int z = 0; z < kKnownDims.z; ++z)
        for (int y = 0; y < kKnownDims.y; ++y)
            for (int x = 0; x < kKnownDims.x; ++x)
                for (int c = 0; c < channels; ++c) {
                    uint16_t v = uint16_t(knownValue(StoredKind::U16, x, y, z) + 1000 * c);
                    bytes.append(reinterpret_cast<const char*>(&v), 2);
                }
    return bytes;
}

std::vector<float> channelValues(int c) {
    std::vector<float> values = knownValues(StoredKind::U16, kKnownDims);
    for (float& v : values) v = float(uint16_t(v + float(1000 * c)));  // wraps as stored
    return values;
}

TEST(Readers, MetaImageChannelsAreReadOneAtATime) {
    std::string folder = testFolder();
    const std::string data = channelBytes(3);
    writeFile(folder + "/rgb.mha",
              metaHeader(StoredKind::U16, false, "ElementNumberOfChannels = 3\n", "LOCAL") + data);
    writeFile(folder + "/rgb_z.mha", metaHeader(StoredKind::U16, false,
                                                "ElementNumberOfChannels = 3\nCompressedData = "
                                                "True\n",
                                                "LOCAL") +
                                         zlibBytes(data));
    for (const char* name : {"/rgb.mha", "/rgb_z.mha"})
        for (int c = 0; c < 3; ++c) {
            SCOPED_TRACE(std::string(name) + " channel " + std::to_string(c));
            ReaderOptions options;
            options.channel = c;
            auto source = openVolumeSource(folder + name, options);
            EXPECT_NE(source->desc().source.find("channel " + std::to_string(c) + " of 3"),
                      std::string::npos);
            expectSlabsEqual(*source, channelValues(c));
        }
    expectError<IoError>([&] { openVolumeSource(folder + "/rgb.mha"); },
                         {"rgb.mha", "has 3 channels", "--channel 0..2"});
    ReaderOptions beyond;
    beyond.channel = 3;
    expectError<IoError>([&] { openVolumeSource(folder + "/rgb.mha", beyond); }, {"(not 3)"});
    // A file shorter than its channels need is refused before any read.
    writeFile(folder + "/short.mha",
              metaHeader(StoredKind::U16, false, "ElementNumberOfChannels = 3\n", "LOCAL") +
                  data.substr(0, data.size() / 2));
    ReaderOptions first;
    first.channel = 0;
    expectError<IoError>([&] { openVolumeSource(folder + "/short.mha", first); }, {"too short"});
}

TEST(Readers, Nrrd4dChannelsComeFromTheFirstAxis) {
    std::string folder = testFolder();
    writeFile(folder + "/v.nrrd",
              "NRRD0005\ntype: uint16\ndimension: 4\nsizes: 2 19 13 7\n"
              "kinds: vector domain domain domain\n"
              "space directions: none (1,0,0) (0,2,0) (0,0,3)\nendian: little\nencoding: raw\n\n" +
                  channelBytes(2));
    for (int c = 0; c < 2; ++c) {
        ReaderOptions options;
        options.channel = c;
        auto source = openVolumeSource(folder + "/v.nrrd", options);
        EXPECT_EQ(source->desc().dims, kKnownDims);
        EXPECT_EQ(source->desc().spacing, glm::dvec3(1, 2, 3));
        expectSlabsEqual(*source, channelValues(c));
    }
    expectError<IoError>([&] { openVolumeSource(folder + "/v.nrrd"); }, {"has 2 channels"});
}

TEST(Readers, AChannelOfAOneChannelVolume) {
    std::string folder = testFolder();
    writeFile(folder + "/one.mha", metaHeader(StoredKind::U16, false, "", "LOCAL") +
                                       knownBytes(StoredKind::U16, kKnownDims, false));
    ReaderOptions zero, one;
    zero.channel = 0, one.channel = 1;
    expectKnownVolume(folder + "/one.mha", StoredKind::U16);
    EXPECT_NO_THROW(openVolumeSource(folder + "/one.mha", zero));
    expectError<IoError>([&] { openVolumeSource(folder + "/one.mha", one); }, {"has one channel"});
    NiftiSpec spec;
    writeNifti(folder + "/v.nii", spec, knownBytes(StoredKind::U8, kKnownDims, false));
    expectError<InputError>([&] { openVolumeSource(folder + "/v.nii", one); },
                            {"--channel 1", "not to nifti"});
}

}  // namespace
}  // namespace brickray::test
