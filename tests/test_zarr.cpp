// The Zarr reader against the stores python-zarr 2.13 writes (Zarr v2, OME-Zarr 0.4): every dtype
// brickray reads and a big-endian one; blosc (lz4 + shuffle, zstd + bitshuffle, zlib, blosclz),
// zlib, gzip, zstd, lz4 and no compressor; F order, the "/" separator, edge chunks (37x23x19 in
// chunks of 16x8x5) and missing chunks read as the fill value; a two-level multiscale image
// with scale and translation; a 5D t, c, z, y, x image of two channels. Zarr v3 (OME-Zarr 0.5)
// stores, which this python-zarr cannot write, are written by the same script by hand: JSON,
// and chunks encoded with numcodecs. The script also writes what each volume holds as float32
// (NumPy's conversion), so every voxel is checked against the library that wrote it.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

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

constexpr const char* kWriterScript = R"PY(
import json, os, struct, sys, zlib, gzip
import numpy as np, zarr, numcodecs
from numcodecs import Blosc
out = sys.argv[1]
Z, Y, X = 19, 23, 37
CHUNKS = (5, 8, 16)
z, y, x = np.meshgrid(np.arange(Z), np.arange(Y), np.arange(X), indexing="ij")
base = (x * 7 + y * 13 + z * 29) % 251

def dump(name, data):
    np.ascontiguousarray(data, dtype=np.float32).tofile(f"{out}/{name}.f32")

def array(name, data, **kw):
    kw.setdefault("chunks", CHUNKS)
    a = zarr.open(f"{out}/{name}", mode="w", shape=data.shape, dtype=kw.pop("dtype", data.dtype), **kw)
    a[...] = data
    return a

formulas = {
    "|u1": base, "|i1": base - 125, "<u2": base * 257, "<i2": base * 131 - 16000,
    "<u4": base * 16777259 + 3, "<i4": base * -8388617 + 1000001,
    "<f4": base * 0.37 - 20.0, "<f8": base * 1.000001e-3 + 1.0e4,
    ">u2": base * 257, ">f8": base * 1.000001e-3 + 1.0e4, ">i4": base * -8388617 + 1000001,
}
for dtype, values in formulas.items():
    data = np.asarray(values).astype(dtype)
    name = "dtype_" + dtype.replace(">", "be").replace("<", "").replace("|", "")
    array(name + ".zarr", data)
    dump(name, data)

vol = (base * 211 + 5).astype("u2")
dump("vol", vol)
compressors = {
    "blosc_lz4": Blosc("lz4", 5, Blosc.SHUFFLE), "blosc_zstd": Blosc("zstd", 3, Blosc.BITSHUFFLE),
    "blosc_zlib": Blosc("zlib", 4, Blosc.NOSHUFFLE), "blosc_blosclz": Blosc("blosclz", 5, Blosc.SHUFFLE),
    "zlib": numcodecs.Zlib(5), "gzip": numcodecs.GZip(5), "zstd": numcodecs.Zstd(3),
    "lz4": numcodecs.LZ4(), "none": None,
}
for name, compressor in compressors.items():
    array(f"codec_{name}.zarr", vol, compressor=compressor)
array("order_f.zarr", vol, order="F", compressor=numcodecs.Zstd(1))
array("slash.zarr", vol, dimension_separator="/", compressor=numcodecs.Zlib(1))

# Missing chunks: only the planes 5..9 written, the rest never stored, read as fill_value.
sparse = np.full(vol.shape, 7, "u2")
sparse[5:10] = vol[5:10]
a = zarr.open(f"{out}/missing.zarr", mode="w", shape=vol.shape, chunks=CHUNKS, dtype="u2",
              fill_value=7)
a[5:10] = vol[5:10]
for key in list(a.store.keys()):  # write_empty_chunks may have stored fill-only chunks
    if not key.startswith(".") and not key.startswith("1."):
        del a.store[key]
dump("missing", sparse)
nan = np.full(vol.shape, np.nan, "f4")
nan[:5] = vol[:5]
a = zarr.open(f"{out}/missing_nan.zarr", mode="w", shape=vol.shape, chunks=CHUNKS, dtype="f4",
              fill_value=np.nan)
a[:5] = vol[:5]
dump("missing_nan", nan)

def write_ome(name, levels, axes, global_scale=None):
    group = zarr.open_group(f"{out}/{name}", mode="w")
    datasets = []
    for i, (data, scale, translation, chunks) in enumerate(levels):
        group.create_dataset(str(i), data=data, chunks=chunks, compressor=Blosc("zstd", 1, Blosc.SHUFFLE))
        datasets.append({"path": str(i), "coordinateTransformations": [
            {"type": "scale", "scale": scale}, {"type": "translation", "translation": translation}]})
    image = {"version": "0.4", "name": name, "axes": axes, "datasets": datasets}
    if global_scale:
        image["coordinateTransformations"] = [{"type": "scale", "scale": global_scale}]
    group.attrs["multiscales"] = [image]

space = [{"name": n, "type": "space", "unit": "micrometer"} for n in "zyx"]
level1 = vol[::2, ::2, ::2]
write_ome("ome.zarr", [(vol, [2.0, 0.5, 0.25], [1.0, 2.0, 3.0], CHUNKS),
                       (level1, [4.0, 1.0, 0.5], [2.0, 2.25, 3.125], CHUNKS)], space,
          global_scale=[1.0, 2.0, 1.0])
dump("ome_l0", vol)
dump("ome_l1", level1)

T, C = 3, 2
tczyx = np.stack([np.stack([(vol + 1000 * c + 7 * t).astype("u2") for c in range(C)])
                  for t in range(T)])
axes5 = [{"name": "t", "type": "time", "unit": "second"}, {"name": "c", "type": "channel"}] + space
write_ome("tczyx.ome.zarr", [(tczyx, [1.0, 1.0, 3.0, 1.5, 1.5], [0.0] * 5, (1, 2) + CHUNKS)], axes5)
for c in range(C):
    dump(f"tczyx_c{c}", tczyx[0, c])
array("czyx_f.zarr", tczyx[0], chunks=(2,) + CHUNKS, order="F", compressor=numcodecs.LZ4())

# Zarr v3 and OME-Zarr 0.5, hand-written.
def crc32c(data):
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF

def write_v3(folder, data, chunks, codecs, key, encode, attributes=None, skip=()):
    os.makedirs(folder, exist_ok=True)
    meta = {"zarr_format": 3, "node_type": "array", "shape": list(data.shape),
            "data_type": str(data.dtype.newbyteorder("=")), "fill_value": 0,
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": list(chunks)}},
            "chunk_key_encoding": key, "codecs": codecs}
    json.dump(meta, open(f"{folder}/zarr.json", "w"))
    grid = [-(-s // c) for s, c in zip(data.shape, chunks)]
    sep = key.get("configuration", {}).get("separator", "/" if key["name"] == "default" else ".")
    for index in np.ndindex(*grid):
        if index in skip:
            continue
        block = np.zeros(chunks, data.dtype)
        part = data[tuple(slice(i * c, (i + 1) * c) for i, c in zip(index, chunks))]
        block[tuple(slice(0, s) for s in part.shape)] = part
        name = sep.join(map(str, index))
        path = f"{folder}/" + ("c" + sep + name if key["name"] == "default" else name)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        open(path, "wb").write(encode(block))

v3chunks = (5, 8, 16)
write_v3(f"{out}/v3_gzip.zarr", vol, v3chunks,
         [{"name": "bytes", "configuration": {"endian": "little"}},
          {"name": "gzip", "configuration": {"level": 5}}],
         {"name": "default", "configuration": {"separator": "/"}},
         lambda b: gzip.compress(b.astype("<u2").tobytes()), skip={(1, 1, 1)})
v3gzip = vol.copy()
v3gzip[5:10, 8:16, 16:32] = 0
dump("v3_gzip", v3gzip)
# transpose [2, 1, 0] (the chunk stored x slowest), big-endian bytes, blosc.
write_v3(f"{out}/v3_transpose.zarr", vol.astype("f4"), v3chunks,
         [{"name": "transpose", "configuration": {"order": [2, 1, 0]}},
          {"name": "bytes", "configuration": {"endian": "big"}},
          {"name": "blosc", "configuration": {"cname": "lz4", "clevel": 5, "shuffle": "shuffle",
                                              "typesize": 4, "blocksize": 0}}],
         {"name": "default", "configuration": {"separator": "."}},
         lambda b: Blosc("lz4", 5, Blosc.SHUFFLE).encode(np.ascontiguousarray(b.T).astype(">f4").tobytes()))
# v2 chunk keys, zstd and a crc32c, in an OME-Zarr 0.5 group.
os.makedirs(f"{out}/v3_ome.zarr", exist_ok=True)
def zstd_crc(b):
    data = numcodecs.Zstd(3).encode(b.astype("<i2").tobytes())
    return data + struct.pack("<I", crc32c(data))
signed = (base * 131 - 16000).astype("i2")
write_v3(f"{out}/v3_ome.zarr/s0", signed, v3chunks,
         [{"name": "bytes", "configuration": {"endian": "little"}}, {"name": "zstd"},
          {"name": "crc32c"}], {"name": "v2"}, zstd_crc)
dump("v3_ome", signed)
json.dump({"zarr_format": 3, "node_type": "group", "attributes": {"ome": {"version": "0.5",
           "multiscales": [{"axes": space, "datasets": [{"path": "s0", "coordinateTransformations": [
               {"type": "scale", "scale": [3.0, 2.0, 1.0]}]}]}]}}},
          open(f"{out}/v3_ome.zarr/zarr.json", "w"))

# Sharding: shards of 2x2x2 chunks, the index at the end with a crc32c (a chunk absent from its
# shard, a shard absent), and at the start without one.
def write_sharded(folder, data, shard, inner, at_end, crc, skip_chunks=(), skip_shards=()):
    os.makedirs(folder, exist_ok=True)
    index_codecs = [{"name": "bytes", "configuration": {"endian": "little"}}]
    index_codecs += [{"name": "crc32c"}] if crc else []
    inner_codecs = [{"name": "bytes", "configuration": {"endian": "little"}},
                    {"name": "zstd", "configuration": {"level": 1, "checksum": False}}]
    meta = {"zarr_format": 3, "node_type": "array", "shape": list(data.shape),
            "data_type": str(data.dtype), "fill_value": 0,
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": list(shard)}},
            "chunk_key_encoding": {"name": "default"},
            "codecs": [{"name": "sharding_indexed", "configuration": {
                "chunk_shape": list(inner), "codecs": inner_codecs, "index_codecs": index_codecs,
                "index_location": "end" if at_end else "start"}}]}
    json.dump(meta, open(f"{folder}/zarr.json", "w"))
    per = [s // c for s, c in zip(shard, inner)]
    index_bytes = int(np.prod(per)) * 16 + (4 if crc else 0)
    for sidx in np.ndindex(*[-(-n // s) for n, s in zip(data.shape, shard)]):
        if sidx in skip_shards:
            continue
        payload, entries = b"", []
        for cidx in np.ndindex(*per):
            g = tuple(s * p + c for s, p, c in zip(sidx, per, cidx))
            part = data[tuple(slice(i * c, (i + 1) * c) for i, c in zip(g, inner))]
            if g in skip_chunks or part.size == 0:
                entries.append((2**64 - 1, 2**64 - 1))
                continue
            block = np.zeros(inner, data.dtype)
            block[tuple(slice(0, s) for s in part.shape)] = part
            encoded = numcodecs.Zstd(1).encode(block.astype("<u2").tobytes())
            entries.append(((0 if at_end else index_bytes) + len(payload), len(encoded)))
            payload += encoded
        index = b"".join(struct.pack("<QQ", o, n) for o, n in entries)
        index += struct.pack("<I", crc32c(index)) if crc else b""
        path = f"{folder}/c/" + "/".join(map(str, sidx))
        os.makedirs(os.path.dirname(path), exist_ok=True)
        open(path, "wb").write(payload + index if at_end else index + payload)

write_sharded(f"{out}/v3_shard.zarr", vol, (10, 16, 32), v3chunks, True, True,
              skip_chunks={(1, 1, 1)}, skip_shards={(1, 0, 1)})
sharded = vol.copy()
sharded[5:10, 8:16, 16:32] = 0
sharded[10:, :16, 32:] = 0
dump("v3_shard", sharded)
write_sharded(f"{out}/v3_shard_start.zarr", vol, (10, 16, 32), v3chunks, False, False)

# Bad stores.
array("flat.zarr", np.zeros((5, 6), "u1"), chunks=(5, 6))
array("bz2.zarr", vol, compressor=numcodecs.BZ2())
array("wrongsize.zarr", vol, compressor=numcodecs.Zlib(1))
open(f"{out}/wrongsize.zarr/0.0.0", "wb").write(zlib.compress(b"\0" * 100))
array("corrupt.zarr", vol, compressor=numcodecs.Zstd(1))
open(f"{out}/corrupt.zarr/1.1.1", "wb").write(b"\x28\xb5\x2f\xfd" + os.urandom(60))
array("complex.zarr", np.zeros((4, 4, 4), "c8"), chunks=(4, 4, 4))
array("badjson.zarr", vol)
open(f"{out}/badjson.zarr/.zarray", "w").write('{"zarr_format": 2, "shape": [')
array("huge.zarr", np.zeros((2, 2, 2), "u1"), chunks=(2, 2, 2))
meta = json.load(open(f"{out}/huge.zarr/.zarray"))
meta["shape"], meta["chunks"] = [2**30, 2**30, 2**30], [2**20, 2**20, 2**20]
json.dump(meta, open(f"{out}/huge.zarr/.zarray", "w"))
)PY";

/// The stores' folder, written once per process; empty when zarr or numcodecs is missing.
const std::string& stores() {
    static test::PythonWrittenFiles files("zarr", "zarr, numcodecs", kWriterScript);
    return files.folder();
}

#define REQUIRE_ZARR() \
    if (stores().empty()) GTEST_SKIP() << "python3-zarr or python3-numcodecs is not installed";

std::vector<float> truth(const std::string& name) {
    return test::readFloat32(stores() + "/" + name + ".f32");
}

/// Every voxel of `source` against the float32 python-zarr wrote for `name`.
void checkVoxels(VolumeSource& source, const std::string& name, int slab = 4) {
    test::expectVoxelsEqual(source, truth(name), name, "zarr", slab);
}

std::unique_ptr<VolumeSource> open(const std::string& name, int level = 0, int channel = -1) {
    ReaderOptions options;
    options.level = level, options.channel = channel;
    return openVolumeSource(stores() + "/" + name, options);
}

/// The message of the error opening (and reading) `name` throws, "" where none.
template <typename E>
std::string errorOf(const std::string& name, int level = 0, int channel = -1) {
    try {
        auto source = open(name, level, channel);
        std::vector<float> all(source->desc().voxelCount());
        source->readSlab(0, source->desc().dims.z, all.data(), nullptr);
    } catch (const E& e) {
        return e.what();
    }
    return "";
}

/// Writes `value` over the byte at `offset` from `from` of the store file `name`.
void overwriteByte(const std::string& name, std::streamoff offset, std::ios::seekdir from,
                   char value) {
    std::fstream file(stores() + "/" + name, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(offset, from);
    file.put(value);
}

void expectMentions(const std::string& message, std::initializer_list<const char*> parts) {
    EXPECT_FALSE(message.empty()) << "no error; expected " << *parts.begin();
    for (const char* part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << "'" << message << "' lacks " << part;
}

TEST(Zarr, EveryDtypeVoxelForVoxel) {
    REQUIRE_ZARR();
    const std::pair<const char*, VoxelType> dtypes[] = {
        {"u1", VoxelType::U8},    {"i1", VoxelType::I16},  {"u2", VoxelType::U16},
        {"i2", VoxelType::I16},   {"u4", VoxelType::F32},  {"i4", VoxelType::F32},
        {"f4", VoxelType::F32},   {"f8", VoxelType::F32},  {"beu2", VoxelType::U16},
        {"bef8", VoxelType::F32}, {"bei4", VoxelType::F32}};
    for (const auto& [dtype, type] : dtypes) {
        SCOPED_TRACE(dtype);
        const std::string name = std::string("dtype_") + dtype;
        auto source = open(name + ".zarr");
        EXPECT_EQ(source->desc().dims, glm::ivec3(37, 23, 19));
        EXPECT_EQ(source->desc().type, type);
        EXPECT_EQ(source->desc().origin, glm::dvec3(0.0));
        checkVoxels(*source, name);
    }
}

TEST(Zarr, EveryCompressorAndLayout) {
    REQUIRE_ZARR();
    for (const char* name : {"codec_blosc_lz4", "codec_blosc_zstd", "codec_blosc_zlib",
                             "codec_blosc_blosclz", "codec_zlib", "codec_gzip", "codec_zstd",
                             "codec_lz4", "codec_none", "order_f", "slash"}) {
        SCOPED_TRACE(name);
        auto source = open(std::string(name) + ".zarr");
        checkVoxels(*source, "vol", name[0] == 'o' ? 19 : 3);
    }
    // The metadata file named instead of its folder.
    checkVoxels(*openVolumeSource(stores() + "/slash.zarr/.zarray"), "vol");
}

TEST(Zarr, MissingChunksAreTheFillValue) {
    REQUIRE_ZARR();
    EXPECT_FALSE(fs::exists(stores() + "/missing.zarr/0.0.0"));
    checkVoxels(*open("missing.zarr"), "missing");
    checkVoxels(*open("missing_nan.zarr"), "missing_nan");
}

TEST(Zarr, RowsForBandedBricking) {
    REQUIRE_ZARR();
    auto source = open("order_f.zarr");
    const std::vector<float> expected = truth("vol");
    std::vector<uint16_t> rows(37 * 7 * 4);
    ASSERT_TRUE(source->readStoredRows(6, 4, 9, 16, rows.data()));
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 7; ++y)
            for (int x = 0; x < 37; ++x)
                ASSERT_EQ(rows[size_t((z * 7 + y) * 37 + x)],
                          expected[size_t(((z + 6) * 23 + y + 9) * 37 + x)]);
    EXPECT_TRUE(source->readStoredRows(0, 0, 0, 0, nullptr));
}

TEST(Zarr, OmeMultiscaleLevelsScaleAndTranslation) {
    REQUIRE_ZARR();
    // World = global scale (1, 2, 1 in z, y, x) * (level scale * index + level translation).
    const glm::dvec3 spacing[] = {{0.25, 1.0, 2.0}, {0.5, 2.0, 4.0}};
    const glm::dvec3 centre[] = {{3.0, 4.0, 1.0}, {3.125, 4.5, 2.0}};
    const glm::ivec3 dims[] = {{37, 23, 19}, {19, 12, 10}};
    for (int level = 0; level < 2; ++level) {
        SCOPED_TRACE(level);
        auto source = open("ome.zarr", level);
        const VolumeDesc desc = source->desc();
        EXPECT_EQ(desc.dims, dims[level]);
        for (int a = 0; a < 3; ++a) {
            EXPECT_DOUBLE_EQ(desc.spacing[a], spacing[level][a]);
            EXPECT_DOUBLE_EQ(desc.origin[a], centre[level][a] - 0.5 * spacing[level][a]);
        }
        EXPECT_TRUE(desc.axisAligned());
        for (const char* part : {"ome-zarr 0.4", "of 2", "micrometer"})
            EXPECT_NE(desc.source.find(part), std::string::npos) << desc.source;
        checkVoxels(*source, "ome_l" + std::to_string(level));
    }
    expectMentions(errorOf<IoError>("ome.zarr", 2), {".zattrs", "2 resolution levels", "0..1"});
}

TEST(Zarr, ChannelsOfFiveAndFourDimensions) {
    REQUIRE_ZARR();
    for (int c = 0; c < 2; ++c) {
        SCOPED_TRACE(c);
        auto source = open("tczyx.ome.zarr", 0, c);
        EXPECT_EQ(source->channels(), 2);
        EXPECT_EQ(source->desc().spacing, glm::dvec3(1.5, 1.5, 3.0));
        EXPECT_NE(source->desc().source.find("time point 0 of 3"), std::string::npos);
        checkVoxels(*source, "tczyx_c" + std::to_string(c));
        checkVoxels(*open("czyx_f.zarr", 0, c), "tczyx_c" + std::to_string(c));
    }
    expectMentions(errorOf<IoError>("tczyx.ome.zarr"), {"2 channels", "--channel 0..1"});
    expectMentions(errorOf<IoError>("tczyx.ome.zarr", 0, 2), {"2 channels", "not 2"});
    expectMentions(errorOf<IoError>("codec_zstd.zarr", 0, 1), {"one channel"});
}

TEST(Zarr, Version3AndOmeZarr05) {
    REQUIRE_ZARR();
    auto gzip = open("v3_gzip.zarr");
    EXPECT_EQ(gzip->desc().type, VoxelType::U16);
    checkVoxels(*gzip, "v3_gzip");
    auto transposed = open("v3_transpose.zarr");
    EXPECT_EQ(transposed->desc().type, VoxelType::F32);
    checkVoxels(*transposed, "vol");
    auto ome = open("v3_ome.zarr");
    EXPECT_EQ(ome->desc().spacing, glm::dvec3(1.0, 2.0, 3.0));
    EXPECT_NE(ome->desc().source.find("ome-zarr 0.5"), std::string::npos) << ome->desc().source;
    checkVoxels(*ome, "v3_ome");
    // A flipped bit fails the checksum.
    overwriteByte("v3_ome.zarr/s0/1.1.1", 9, std::ios::beg, '\x55');
    expectMentions(errorOf<IoError>("v3_ome.zarr"), {"1.1.1", "crc32c"});
}

TEST(Zarr, Version3Sharding) {
    REQUIRE_ZARR();
    checkVoxels(*open("v3_shard.zarr"), "v3_shard");
    checkVoxels(*open("v3_shard_start.zarr"), "vol", 7);
    // A flipped bit in a shard's index fails its checksum.
    overwriteByte("v3_shard.zarr/c/0/0/0", -6, std::ios::end, '\x7f');
    expectMentions(errorOf<IoError>("v3_shard.zarr"), {"c/0/0/0", "index", "crc32c"});
    // An index entry past the end of the file.
    overwriteByte("v3_shard_start.zarr/c/1/1/1", 5, std::ios::beg, '\x40');
    expectMentions(errorOf<IoError>("v3_shard_start.zarr"), {"c/1/1/1", "outside the file"});
}

TEST(Zarr, BrickedEndToEnd) {
    REQUIRE_ZARR();
    BrickingOptions bricking;
    bricking.brickSize = 16;
    bricking.overwrite = true;
    bricking.syncToDisk = false;
    const std::string out = stores() + "/ome.brk";
    brickVolumeToFile(*open("ome.zarr"), out, bricking);
    const DenseVolume volume = BrkFile(out).readDense(0);
    EXPECT_EQ(volume.desc().spacing, open("ome.zarr")->desc().spacing);
    EXPECT_EQ(volume.desc().origin, open("ome.zarr")->desc().origin);
    EXPECT_EQ(volume.values(), truth("ome_l0"));
    // In bands of brick rows (readStoredRows), the same voxels.
    bricking.bandBricks = 1;
    const std::string banded = stores() + "/ome_banded.brk";
    EXPECT_GT(brickVolumeToFile(*open("ome.zarr"), banded, bricking).bandPasses, 0);
    EXPECT_EQ(BrkFile(banded).readDense(0).values(), truth("ome_l0"));
    // Missing chunks: Constant bricks of the fill value.
    const std::string sparse = stores() + "/missing.brk";
    bricking.bandBricks = 0;
    brickVolumeToFile(*open("missing.zarr"), sparse, bricking);
    EXPECT_EQ(BrkFile(sparse).readDense(0).values(), truth("missing"));
}

TEST(Zarr, ErrorsNameTheFileAndTheProblem) {
    REQUIRE_ZARR();
    expectMentions(errorOf<IoError>("flat.zarr"), {"flat.zarr/.zarray", "2 dimensions", "3 to 5"});
    expectMentions(errorOf<IoError>("bz2.zarr"), {"bz2.zarr/.zarray", "compressor 'bz2'"});
    expectMentions(errorOf<IoError>("wrongsize.zarr"), {"wrongsize.zarr/0.0.0", "zlib", "1280"});
    expectMentions(errorOf<IoError>("corrupt.zarr"), {"corrupt.zarr/1.1.1", "zstd"});
    expectMentions(errorOf<IoError>("complex.zarr"), {"complex.zarr/.zarray", "<c8"});
    expectMentions(errorOf<IoError>("badjson.zarr"), {"badjson.zarr/.zarray"});
    expectMentions(errorOf<IoError>("huge.zarr"), {"huge.zarr/.zarray", "chunks"});
    expectMentions(errorOf<IoError>("codec_zstd.zarr", 1), {"one level"});
    expectMentions(errorOf<IoError>("nowhere.zarr"), {"nowhere.zarr", "no such file"});
    fs::create_directories(stores() + "/empty.zarr");
    expectMentions(errorOf<IoError>("empty.zarr"), {"empty.zarr", "not a Zarr store"});
    ReaderOptions dataset;
    dataset.dataset = "/a";
    try {
        openVolumeSource(stores() + "/ome.zarr", dataset);
        ADD_FAILURE() << "--dataset on a Zarr store";
    } catch (const InputError& e) {
        expectMentions(e.what(), {"--dataset"});
    }
}

}  // namespace
}  // namespace brickray
