// The HDF5 reader against the files h5py writes: every stored type, contiguous and chunked +
// gzip datasets, a dataset in a group, a user block, an Imaris file of two resolution levels and
// two channels cropped from datasets padded to whole chunks, a BigDataViewer XML + .h5 (levels,
// setups, a turned and scaled transform), and the errors a wrong file or path gives. h5py also
// writes what each dataset holds as float32 (NumPy's own conversion, which is C's), so every voxel
// is checked against the library that wrote it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "python_written.h"
#include "test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

/// Writes the test files with h5py: for each dataset D also D's values as float32 in
/// NAME.f32 (x fastest), the crop an Imaris reader must deliver.
constexpr const char* kWriterScript = R"PY(
import sys, numpy as np, h5py
out = sys.argv[1]
Z, Y, X = 19, 23, 37
z, y, x = np.meshgrid(np.arange(Z), np.arange(Y), np.arange(X), indexing="ij")
base = (x * 7 + y * 13 + z * 29) % 251

def dump(name, data):
    np.ascontiguousarray(data, dtype=np.float32).tofile(f"{out}/{name}.f32")

formulas = {
    "u1": base, "i1": base - 125, "u2": base * 257, "i2": base * 131 - 16000,
    "u4": base * 16777259 + 3, "i4": base * -8388617 + 1000001,
    "f2": base / 8.0 - 3.0, "f4": base * 0.37 - 20.0, "f8": base * 1.000001e-3 + 1.0e4,
    ">u2": base * 257, ">i4": base * -8388617 + 1000001, ">f8": base * 1.000001e-3 + 1.0e4,
}
for dtype, values in formulas.items():
    data = np.asarray(values).astype(dtype)
    name = dtype.replace(">", "be")
    with h5py.File(f"{out}/plain_{name}.h5", "w") as f:
        f.create_dataset("volume", data=data)
    dump(f"plain_{name}", data)

vol = (base * 211 + 5).astype("u2")
with h5py.File(f"{out}/groups.h5", "w") as f:
    f.create_dataset("g/sub/vol", data=vol, chunks=(8, 8, 8), compression="gzip",
                     compression_opts=4, shuffle=True)
    f.create_dataset("g/flat", data=np.zeros((5, 6), "f4"))
    f.create_dataset("g/wide", data=np.zeros((3, 4, 5), "i8"))
dump("groups", vol)

with h5py.File(f"{out}/lzf.h5", "w") as f:  # h5py's own filter: libhdf5 needs a plugin
    f.create_dataset("volume", data=vol, chunks=(8, 8, 8), compression="lzf")
with h5py.File(f"{out}/two.h5", "w") as f:
    f.create_dataset("a", data=vol)
    f.create_dataset("b", data=vol)
with h5py.File(f"{out}/flat.h5", "w") as f:
    f.create_dataset("image", data=np.zeros((5, 6), "u1"))
with h5py.File(f"{out}/userblock.data", "w", userblock_size=512) as f:
    f.create_dataset("volume", data=vol, chunks=(4, 23, 37), compression="gzip")

# Imaris 5.5: numbers as arrays of one-character strings, data padded to whole chunks.
def text(value):
    return np.array(list(str(value)), dtype="S1")

ext_min, ext_max = (-1.5, 2.0, 10.0), (35.5, 48.0, 48.0)
with h5py.File(f"{out}/image.ims", "w") as f:
    f.attrs["ImarisDataSet"] = text("ImarisDataSet")
    info = f.create_group("DataSetInfo/Image")
    for axis, size in zip("XYZ", (X, Y, Z)):
        info.attrs[axis] = text(size)
    for a in range(3):
        info.attrs[f"ExtMin{a}"] = text(ext_min[a])
        info.attrs[f"ExtMax{a}"] = text(ext_max[a])
    sizes = [(Z, Y, X), ((Z + 1) // 2, (Y + 1) // 2, (X + 1) // 2)]
    for r, (sz, sy, sx) in enumerate(sizes):
        chunk = (8, 16, 16)
        padded = tuple(-(-s // c) * c for s, c in zip((sz, sy, sx), chunk))
        for c in range(2):
            data = np.full(padded, 65535, "u2")
            zz, yy, xx = np.meshgrid(np.arange(sz), np.arange(sy), np.arange(sx), indexing="ij")
            data[:sz, :sy, :sx] = (xx * 3 + yy * 101 + zz * 1009 + c * 20000 + r * 7) % 60000
            group = f.create_group(f"DataSet/ResolutionLevel {r}/TimePoint 0/Channel {c}")
            group.create_dataset("Data", data=data, chunks=chunk, compression="gzip")
            for axis, size in zip("XYZ", (sx, sy, sz)):
                group.attrs["ImageSize" + axis] = text(size)
            dump(f"image_r{r}_c{c}", data[:sz, :sy, :sx])
with h5py.File(f"{out}/image.ims", "r") as f, h5py.File(f"{out}/oversized.ims", "w") as g:
    for name in ("DataSet", "DataSetInfo"):
        f.copy(name, g)
    g["DataSet/ResolutionLevel 0/TimePoint 0/Channel 0"].attrs["ImageSizeY"] = text(33)

# BigDataViewer (as npy2bdv and BDV write it): u16 voxels stored as i16 cells, levels in
# s%02d/resolutions (x, y, z), and in the XML each setup's ViewTransforms, the first listed
# applied last: a turn of 30 degrees about z with a translation, after the voxel size.
cos, sin = np.cos(np.radians(30)), np.sin(np.radians(30))
turn = f"{cos!r} {-sin!r} 0 5 {sin!r} {cos!r} 0 -3 0 0 1 2"
with h5py.File(f"{out}/bdv.h5", "w") as f:
    for setup in range(2):
        f.create_dataset(f"s{setup:02d}/resolutions", data=np.array([[1, 1, 1], [2, 2, 2]], "f8"))
        f.create_dataset(f"s{setup:02d}/subdivisions", data=np.array([[16, 16, 8]] * 2, "i4"))
        for level, (sz, sy, sx) in enumerate([(Z, Y, X), (10, 12, 19)]):
            zz, yy, xx = np.meshgrid(np.arange(sz), np.arange(sy), np.arange(sx), indexing="ij")
            data = ((xx * 977 + yy * 31 + zz * 3001 + setup * 111 + level * 5) % 65536).astype("u2")
            f.create_dataset(f"t00000/s{setup:02d}/{level}/cells", data=data.astype("i2"),
                             chunks=(8, 8, 16), compression="gzip")
            dump(f"bdv_s{setup}_l{level}", data)
registrations = ""
for setup, transforms in enumerate([[turn, "0.5 0 0 0 0 0.5 0 0 0 0 2 0"],
                                    ["1.5 0 0 0 0 1.5 0 0 0 0 3 0"]]):
    registrations += f'<ViewRegistration timepoint="0" setup="{setup}">'
    for affine in transforms:
        registrations += f'<ViewTransform type="affine"><affine>{affine}</affine></ViewTransform>'
    registrations += "</ViewRegistration>"
setups = "".join(f"<ViewSetup><id>{s}</id><name>channel &amp; {s}</name><size>{X} {Y} {Z}</size>"
                 f"<voxelSize><unit>um</unit><size>0.5 0.5 2</size></voxelSize></ViewSetup>"
                 for s in range(2))
with open(f"{out}/bdv.xml", "w") as f:
    f.write(f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- written by the brickray tests -->
<SpimData version="0.2">
  <BasePath type="relative">.</BasePath>
  <SequenceDescription>
    <ImageLoader format="bdv.hdf5"><hdf5 type="relative">bdv.h5</hdf5></ImageLoader>
    <ViewSetups>{setups}</ViewSetups>
    <Timepoints type="range"><first>0</first><last>0</last></Timepoints>
  </SequenceDescription>
  <ViewRegistrations>{registrations}</ViewRegistrations>
</SpimData>
""")
)PY";

/// The test files' folder, written once per process; empty when h5py is missing.
const std::string& testFiles() {
    static test::PythonWrittenFiles files("hdf5", "h5py", kWriterScript);
    return files.folder();
}

#define REQUIRE_H5PY() \
    if (testFiles().empty()) GTEST_SKIP() << "python3-h5py is not installed";

std::vector<float> expected(const std::string& name) {
    return test::readFloat32(testFiles() + "/" + name + ".f32");
}

/// Every voxel of `source` against the float32 h5py wrote for `name`.
void expectVoxels(VolumeSource& source, const std::string& name, int slab = 5) {
    test::expectVoxelsEqual(source, expected(name), name, "h5py", slab);
}

ReaderOptions dataset(const std::string& path) {
    ReaderOptions options;
    options.dataset = path;
    return options;
}

template <typename E, typename F>
void expectError(F&& open, std::initializer_list<std::string> parts) {
    try {
        open();
        ADD_FAILURE() << "no error; expected one mentioning " << *parts.begin();
    } catch (const E& e) {
        for (const std::string& part : parts)
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
                << "'" << e.what() << "' does not mention '" << part << "'";
    }
}

TEST(Hdf5, EveryStoredTypeVoxelForVoxel) {
    REQUIRE_H5PY();
    const std::pair<const char*, VoxelType> types[] = {
        {"u1", VoxelType::U8},    {"i1", VoxelType::I16},   {"u2", VoxelType::U16},
        {"i2", VoxelType::I16},   {"u4", VoxelType::F32},   {"i4", VoxelType::F32},
        {"f2", VoxelType::F32},   {"f4", VoxelType::F32},   {"f8", VoxelType::F32},
        {"beu2", VoxelType::U16}, {"bei4", VoxelType::F32}, {"bef8", VoxelType::F32}};
    for (const auto& [dtype, type] : types) {
        SCOPED_TRACE(dtype);
        const std::string name = std::string("plain_") + dtype;
        auto source = openVolumeSource(testFiles() + "/" + name + ".h5");
        const VolumeDesc desc = source->desc();
        EXPECT_EQ(desc.dims, glm::ivec3(37, 23, 19));
        EXPECT_EQ(desc.type, type);
        EXPECT_EQ(desc.spacing, glm::dvec3(1.0));
        EXPECT_NE(desc.source.find("dataset /volume"), std::string::npos) << desc.source;
        expectVoxels(*source, name);
    }
}

TEST(Hdf5, ChunkedGzipDatasetInAGroup) {
    REQUIRE_H5PY();
    const std::string path = testFiles() + "/groups.h5";
    for (const char* name : {"/g/sub/vol", "g/sub/vol"}) {
        auto source = openVolumeSource(path, dataset(name));
        EXPECT_EQ(source->desc().dims, glm::ivec3(37, 23, 19));
        EXPECT_EQ(source->desc().type, VoxelType::U16);
        expectVoxels(*source, "groups", 3);
    }
    // The file's only 3D numeric dataset (the others are 2D or 64-bit) without --dataset.
    auto only = openVolumeSource(path);
    EXPECT_NE(only->desc().source.find("/g/sub/vol"), std::string::npos) << only->desc().source;
    // Rows for banded bricking: the same voxels as the planes they come from.
    const std::vector<float> truth = expected("groups");
    std::vector<uint16_t> rows(37 * 7 * 4);
    ASSERT_TRUE(only->readStoredRows(6, 4, 9, 16, rows.data()));
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 7; ++y)
            for (int x = 0; x < 37; ++x)
                ASSERT_EQ(rows[size_t((z * 7 + y) * 37 + x)],
                          truth[size_t(((z + 6) * 23 + y + 9) * 37 + x)]);
}

TEST(Hdf5, UserBlockFoundByContent) {
    REQUIRE_H5PY();
    auto source = openVolumeSource(testFiles() + "/userblock.data");
    expectVoxels(*source, "groups", 4);
}

TEST(Hdf5, ImarisLevelsAndChannelsCroppedToImageSize) {
    REQUIRE_H5PY();
    const std::string path = testFiles() + "/image.ims";
    const glm::ivec3 sizes[] = {{37, 23, 19}, {19, 12, 10}};
    const glm::dvec3 extMin(-1.5, 2.0, 10.0), extMax(35.5, 48.0, 48.0);
    for (int level = 0; level < 2; ++level)
        for (int channel = 0; channel < 2; ++channel) {
            SCOPED_TRACE("level " + std::to_string(level) + " channel " + std::to_string(channel));
            ReaderOptions options;
            options.level = level, options.channel = channel;
            auto source = openVolumeSource(path, options);
            const VolumeDesc desc = source->desc();
            EXPECT_EQ(desc.dims, sizes[level]);
            EXPECT_EQ(desc.type, VoxelType::U16);
            EXPECT_EQ(source->channels(), 2);
            EXPECT_EQ(desc.origin, extMin);
            for (int a = 0; a < 3; ++a)
                EXPECT_DOUBLE_EQ(desc.spacing[a], (extMax[a] - extMin[a]) / sizes[level][a]);
            EXPECT_NE(desc.source.find("channel " + std::to_string(channel) + " of 2"),
                      std::string::npos)
                << desc.source;
            expectVoxels(*source,
                         "image_r" + std::to_string(level) + "_c" + std::to_string(channel));
        }
    expectError<IoError>([&] { openVolumeSource(path); }, {path, "2 channels", "--channel 0..1"});
    ReaderOptions third;
    third.channel = 0, third.level = 2;
    expectError<IoError>([&] { openVolumeSource(path, third); },
                         {path, "2 resolution levels", "--level 0..1"});
    const std::string oversized = testFiles() + "/oversized.ims";
    ReaderOptions first;
    first.channel = 0;
    expectError<IoError>([&] { openVolumeSource(oversized, first); },
                         {oversized, "image size 37x33x19", "larger than dataset", "(24, 32, 48)"});
    // --dataset reads the padded dataset as it is.
    auto padded = openVolumeSource(path, dataset("/DataSet/ResolutionLevel 0/TimePoint 0/"
                                                 "Channel 1/Data"));
    EXPECT_EQ(padded->desc().dims, glm::ivec3(48, 32, 24));
}

TEST(Hdf5, ImarisBrickedEndToEnd) {
    REQUIRE_H5PY();
    ReaderOptions options;
    options.channel = 1;
    auto source = openVolumeSource(testFiles() + "/image.ims", options);
    BrickingOptions bricking;
    bricking.brickSize = 16;
    bricking.overwrite = true;
    bricking.syncToDisk = false;
    const std::string out = testFiles() + "/image_c1.brk";
    brickVolumeToFile(*source, out, bricking);
    BrkFile file(out);
    const DenseVolume volume = file.readDense(0);
    EXPECT_EQ(volume.desc().spacing, source->desc().spacing);
    EXPECT_EQ(volume.values(), expected("image_r0_c1"));
    // In bands of brick rows (readStoredRows: hyperslabs of rows), the same voxels.
    bricking.bandBricks = 1;
    const std::string banded = testFiles() + "/image_c1_banded.brk";
    EXPECT_GT(
        brickVolumeToFile(*openVolumeSource(testFiles() + "/image.ims", options), banded, bricking)
            .bandPasses,
        0);
    EXPECT_EQ(BrkFile(banded).readDense(0).values(), expected("image_r0_c1"));
}

TEST(Hdf5, BigDataViewerXmlLevelsSetupsAndTransform) {
    REQUIRE_H5PY();
    const std::string xml = testFiles() + "/bdv.xml";
    const double c = std::cos(glm::radians(30.0)), s = std::sin(glm::radians(30.0));
    const glm::dmat3 turn(glm::dvec3(c, s, 0.0), glm::dvec3(-s, c, 0.0), glm::dvec3(0, 0, 1));
    const glm::dvec3 translation(5.0, -3.0, 2.0);
    const glm::ivec3 sizes[] = {{37, 23, 19}, {19, 12, 10}};
    for (int level = 0; level < 2; ++level) {
        SCOPED_TRACE("level " + std::to_string(level));
        const double factor = level == 0 ? 1.0 : 2.0;
        ReaderOptions options;
        options.channel = 0, options.level = level;
        auto source = openVolumeSource(xml, options);
        const VolumeDesc desc = source->desc();
        EXPECT_EQ(desc.dims, sizes[level]);
        EXPECT_EQ(desc.type, VoxelType::U16);
        EXPECT_EQ(source->channels(), 2);
        const glm::dvec3 spacing = factor * glm::dvec3(0.5, 0.5, 2.0);
        // Every level's box starts where level 0's does: its first centre lies (s - 1)/2
        // full-resolution voxels in.
        const glm::dvec3 corner = translation - turn * (0.5 * glm::dvec3(0.5, 0.5, 2.0));
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(desc.spacing[a], spacing[a], 1e-12);
            EXPECT_NEAR(desc.origin[a], corner[a], 1e-12);
            for (int b = 0; b < 3; ++b) EXPECT_NEAR(desc.direction[a][b], turn[a][b], 1e-12);
        }
        EXPECT_NE(desc.source.find("setup 0 'channel & 0'"), std::string::npos) << desc.source;
        expectVoxels(*source, "bdv_s0_l" + std::to_string(level));
    }
    ReaderOptions second;
    second.channel = 1;
    auto setup1 = openVolumeSource(xml, second);
    EXPECT_EQ(setup1->desc().spacing, glm::dvec3(1.5, 1.5, 3.0));
    EXPECT_TRUE(setup1->desc().axisAligned());
    expectVoxels(*setup1, "bdv_s1_l0");
    expectError<IoError>([&] { openVolumeSource(xml); }, {xml, "2 channels", "--channel 0..1"});
    // The .h5 alone: the same voxels, without the XML's transform (and saying so); level 1's
    // voxels are two of level 0's.
    second.level = 1;
    auto alone = openVolumeSource(testFiles() + "/bdv.h5", second);
    EXPECT_EQ(alone->desc().spacing, glm::dvec3(2.0));
    EXPECT_NE(alone->desc().source.find("without its XML"), std::string::npos);
    expectVoxels(*alone, "bdv_s1_l1");
}

TEST(Hdf5, BigDataViewerXmlErrors) {
    REQUIRE_H5PY();
    const std::string folder = testFiles();
    auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(folder + "/" + name) << text;
        return folder + "/" + name;
    };
    const std::string loader =
        R"(<?xml version="1.0"?><SpimData><SequenceDescription><ImageLoader format="bdv.n5">)"
        R"(<n5>x.n5</n5></ImageLoader></SequenceDescription></SpimData>)";
    std::string path = write("n5.xml", loader);
    expectError<IoError>([&] { openVolumeSource(path); }, {path, "bdv.n5", "not supported"});
    path = write("broken.xml", "<?xml version=\"1.0\"?><SpimData><BasePath>.</SpimData>");
    expectError<IoError>([&] { openVolumeSource(path); }, {path, "XML", "at byte"});
    path = write("missing.xml",
                 R"(<SpimData><SequenceDescription><ImageLoader format="bdv.hdf5">)"
                 R"(<hdf5 type="relative">nowhere.h5</hdf5></ImageLoader><ViewSetups><ViewSetup>)"
                 R"(<id>0</id></ViewSetup></ViewSetups></SequenceDescription></SpimData>)");
    expectError<IoError>([&] { openVolumeSource(path); }, {"nowhere.h5"});
}

TEST(Hdf5, ErrorsNameTheFileAndTheProblem) {
    REQUIRE_H5PY();
    const std::string groups = testFiles() + "/groups.h5";
    expectError<IoError>([&] { openVolumeSource(groups, dataset("/g/nope")); },
                         {groups, "no dataset /g/nope", "/g/sub/vol (19, 23, 37) u16"});
    expectError<IoError>([&] { openVolumeSource(groups, dataset("/missing/deeper/x")); },
                         {groups, "no dataset /missing/deeper/x"});
    expectError<IoError>([&] { openVolumeSource(groups, dataset("/g/flat")); },
                         {groups, "/g/flat (5, 6) f32", "2D"});
    expectError<IoError>([&] { openVolumeSource(groups, dataset("/g/wide")); },
                         {groups, "64-bit integers", "not supported"});
    expectError<IoError>([&] { openVolumeSource(groups, dataset("/g/sub")); },
                         {groups, "/g/sub is a group"});
    const std::string two = testFiles() + "/two.h5";
    expectError<IoError>([&] { openVolumeSource(two); },
                         {two, "2 3D datasets", "--dataset", "/a", "/b"});
    const std::string flat = testFiles() + "/flat.h5";
    expectError<IoError>([&] { openVolumeSource(flat); },
                         {flat, "no 3D numeric dataset", "/image"});
    // A filter that libhdf5 has no plugin for (h5py registers LZF in its own process only).
    const std::string lzf = testFiles() + "/lzf.h5";
    try {
        auto source = openVolumeSource(lzf);
        expectVoxels(*source, "groups");  // a plugin on HDF5_PLUGIN_PATH decodes it
    } catch (const IoError& e) {
        for (const char* part : {"filter 32000", "lzf", "HDF5_PLUGIN_PATH"})
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    ReaderOptions channel;
    channel.channel = 1;
    expectError<InputError>([&] { openVolumeSource(two, channel); }, {two, "--channel"});
    // A file that is not HDF5 but named so.
    const std::string fake = testFiles() + "/fake.h5";
    std::ofstream(fake) << "not an HDF5 file at all";
    expectError<IoError>([&] { openVolumeSource(fake); }, {fake, "HDF5"});
    // --dataset on a format that has none.
    expectError<InputError>([&] { openVolumeSource("gen:vessels:16", dataset("/a")); },
                            {"--dataset", "applies to HDF5"});
}

}  // namespace
}  // namespace brickray
