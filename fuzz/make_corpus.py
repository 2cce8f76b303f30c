#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz harnesses (fuzz/corpus/NAME/): a few small valid inputs
per harness, each at most a few KiB, in the framing each harness reads (see the comment at the
top of fuzz/fuzz_NAME.cpp). Run from the repository root:
    python3 fuzz/make_corpus.py BRICKRAY   (the brickray tool, for the .brk seeds; oiiotool for TIFF)
Crash inputs kept as regression tests (crash-*, regress-*) are not touched."""
import gzip
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
DATA_MARKER = b"\n@@DATA@@\n"


def put(harness, name, data):
    folder = os.path.join(ROOT, harness)
    os.makedirs(folder, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def voxels(dims, fmt="B", scale=1):
    x, y, z = dims
    return struct.pack("<%d%s" % (x * y * z, fmt),
                       *[((i + 3 * j + 7 * k) * scale) % 251 for k in range(z) for j in range(y) for i in range(x)])


def raw_seeds():
    d = voxels((5, 4, 3))
    put("raw", "u8", bytes([0, 4, 3, 2, 0]) + d)
    put("raw", "u8-header16", bytes([0, 4, 3, 2, 16]) + b"H" * 16 + d)
    put("raw", "u16-big", bytes([1 | 4, 3, 2, 1, 4]) + b"HEAD" + struct.pack(">24H", *range(24)))
    put("raw", "f32", bytes([3, 1, 1, 1, 0]) + struct.pack("<8f", *[0.5 * i for i in range(8)]))


def nrrd_header(dims, type_, encoding, extra=""):
    return ("NRRD0004\ntype: %s\ndimension: 3\nsizes: %d %d %d\nencoding: %s\n%s" %
            (type_, *dims, encoding, extra))


def nrrd_seeds():
    dims = (5, 4, 3)
    d = voxels(dims)
    put("nrrd", "attached-raw", nrrd_header(dims, "uchar", "raw", "spacings: 1 2 0.5\n\n").encode() + d)
    put("nrrd", "attached-gzip", nrrd_header(dims, "uchar", "gzip", "space origin: (1,2,3)\n\n").encode() +
        gzip.compress(d, mtime=0))
    put("nrrd", "attached-short-big", nrrd_header(dims, "short", "raw", "endian: big\nmin: 0\nmax: 250\n\n").encode() +
        struct.pack(">60h", *range(-30, 30)))
    put("nrrd", "detached-raw", nrrd_header(dims, "uchar", "raw", "data file: data.raw\n").encode() + DATA_MARKER + d)
    put("nrrd", "detached-gzip-skip", nrrd_header(dims, "float", "gzip",
        "space directions: (1,0,0) (0,2,0) (0,0,1)\nbyte skip: 4\ndata file: data.raw\n").encode() +
        DATA_MARKER + gzip.compress(b"SKIP" + struct.pack("<60f", *range(60)), mtime=0))
    put("nrrd", "detached-lineskip", nrrd_header(dims, "uchar", "raw", "line skip: 1\ndatafile: data.raw\n").encode() +
        DATA_MARKER + b"a line\n" + d)


def nifti1(dims, datatype, bitpix, data, slope=0.0):
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1.0, 1.0, 2.0, 0.5, 1, 1, 1, 1)
    struct.pack_into("<fff", h, 108, 352.0, slope, 1.0)
    struct.pack_into("<4s", h, 344, b"n+1\0")
    return bytes(h) + b"\0" * 4 + data


def nifti2(dims, datatype, bitpix, data):
    h = bytearray(540)
    struct.pack_into("<i", h, 0, 540)
    struct.pack_into("<8s", h, 4, b"n+2\0\r\n\x1a\n")
    struct.pack_into("<hh", h, 12, datatype, bitpix)
    struct.pack_into("<8q", h, 16, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<8d", h, 104, 1.0, 1.0, 1.0, 1.0, 1, 1, 1, 1)
    struct.pack_into("<q", h, 168, 544)
    return bytes(h) + b"\0" * 4 + data


def nifti_seeds():
    dims = (5, 4, 3)
    one = nifti1(dims, 2, 8, voxels(dims))
    two = nifti2(dims, 4, 16, struct.pack("<60h", *range(-30, 30)))
    put("nifti", "nifti1-plain", b"\0" + one)
    put("nifti", "nifti1-gzip-by-harness", b"\1" + one)
    put("nifti", "nifti1-gzip", b"\2" + gzip.compress(one, mtime=0))
    put("nifti", "nifti1-f32-slope", b"\0" + nifti1(dims, 16, 32, struct.pack("<60f", *range(60)), slope=2.0))
    put("nifti", "nifti2-plain", b"\0" + two)
    put("nifti", "nifti2-gzip", b"\2" + gzip.compress(two, mtime=0))


def mha_header(dims, type_, data_file, extra=""):
    return ("ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = %s\n%s"
            "ElementDataFile = %s\n" % (*dims, type_, extra, data_file))


def metaimage_seeds():
    dims = (5, 4, 3)
    d = voxels(dims)
    put("metaimage", "mha-raw", mha_header(dims, "MET_UCHAR", "LOCAL", "ElementSpacing = 1 2 0.5\n").encode() + d)
    put("metaimage", "mha-zlib", mha_header(dims, "MET_UCHAR", "LOCAL",
        "CompressedData = True\nCompressedDataSize = %d\n" % len(zlib.compress(d))).encode() + zlib.compress(d))
    put("metaimage", "mha-short-msb", mha_header(dims, "MET_SHORT", "LOCAL",
        "BinaryDataByteOrderMSB = True\nOffset = 1 2 3\n").encode() + struct.pack(">60h", *range(-30, 30)))
    put("metaimage", "mhd-raw", mha_header(dims, "MET_FLOAT", "data.raw", "HeaderSize = 4\n").encode() +
        DATA_MARKER + b"SKIP" + struct.pack("<60f", *range(60)))
    put("metaimage", "mhd-zlib", mha_header(dims, "MET_USHORT", "data.raw", "CompressedData = True\n").encode() +
        DATA_MARKER + zlib.compress(struct.pack("<60H", *range(60))))


def tiff_seeds(tmp):
    """Single-page, multi-page and a two-slice folder, written by oiiotool."""
    def tif(name, args):
        path = os.path.join(tmp, name)
        subprocess.run(["oiiotool", *args, "-o", path], check=True)
        with open(path, "rb") as f:
            return f.read()
    single = tif("single.tif", ["--pattern", "fill:top=0,bottom=1", "8x6", "1", "-d", "uint8"])
    single16 = tif("single16.tif", ["--pattern", "checker:width=2:height=2", "7x5", "1", "-d", "uint16"])
    multi = tif("multi.tif", ["--pattern", "constant:color=0.25", "6x4", "1", "--pattern", "constant:color=0.75",
                "6x4", "1", "--siappend", "-d", "uint8"])
    put("tiff", "single-u8", b"\0" + single)
    put("tiff", "single-u16", b"\0" + single16)
    put("tiff", "multi-page", b"\0" + multi)
    put("tiff", "stack-two-slices", b"\1" + single + DATA_MARKER + single)


def brk_seeds(brickray, tmp):
    """A few tiny .brk files: none / lz4 / zstd, one and two levels, 16-byte payload alignment."""
    cases = [("sphere-none", "gen:sphere:8", ["--codec", "none", "--brick-size", "4", "--region", "4"]),
             ("ramp-lz4", "gen:ramp:10", ["--codec", "lz4", "--brick-size", "8", "--region", "4"]),
             ("vessels-zstd", "gen:vessels:12", ["--codec", "zstd", "--brick-size", "8", "--region", "8"]),
             ("shell-levels", "gen:shell:12", ["--codec", "zstd", "--brick-size", "8", "--region", "4"])]
    for name, source, args in cases:
        path = os.path.join(tmp, name + ".brk")
        subprocess.run([brickray, "brick", source, path, "--align", "16", "--quiet", "--force", *args], check=True)
        with open(path, "rb") as f:
            data = f.read()
        put("brk", name, b"\3" + data)
    put("brk", "sphere-none-checked", b"\0" + open(os.path.join(tmp, "sphere-none.brk"), "rb").read())


def crc32c_table():
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (0x82F63B78 ^ (c >> 1)) if c & 1 else c >> 1
        table.append(c)
    return table


CRC32C = crc32c_table()


def crc32c(data):  # the v3 crc32c codec's checksum (Castagnoli)
    crc = 0xFFFFFFFF
    for b in data:
        crc = CRC32C[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


def zarr_input(mode, files):
    """fuzz_zarr's framing: the mode byte, then "NAME\\n" + bytes per file, split by the marker;
    top-level metadata first (mode bit 4 opens the first file)."""
    first = [".zarray", ".zattrs", "zarr.json"]
    names = sorted(files, key=lambda n: (n not in first, n))
    return bytes([mode]) + DATA_MARKER.join(n.encode() + b"\n" + files[n] for n in names)


def zarr_folder(folder):
    files = {}
    for top, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(top, name)
            files[os.path.relpath(path, folder)] = open(path, "rb").read()
    return files


def zarr_v2_seeds(tmp):
    """Written by python-zarr 2 (Debian's python3-zarr): plain arrays of every compressor and an
    OME-Zarr 0.4 image of two levels."""
    import numpy as np
    import numcodecs
    import zarr
    vol = (np.arange(3 * 4 * 5).reshape(3, 4, 5) * 7 % 251)
    cases = [("v2-raw", 0, vol.astype("u1"), dict(compressor=None)),
             ("v2-blosc", 0, vol.astype("<u2"), dict(compressor=numcodecs.Blosc("lz4", 5, numcodecs.Blosc.SHUFFLE))),
             ("v2-blosc-zstd-bitshuffle", 0, vol.astype("<f4"),
              dict(compressor=numcodecs.Blosc("zstd", 3, numcodecs.Blosc.BITSHUFFLE))),
             ("v2-zlib-order-f-slash", 0, vol.astype("<i2"),
              dict(compressor=numcodecs.Zlib(1), order="F", dimension_separator="/")),
             ("v2-gzip-big", 0, vol.astype(">u2"), dict(compressor=numcodecs.GZip(1))),
             ("v2-zstd-f8-fill", 16, vol.astype("<f8"), dict(compressor=numcodecs.Zstd(1), fill_value=float("nan"))),
             ("v2-lz4-czyx", 2 << 2, np.stack([vol, vol + 1]).astype("<u4"), dict(compressor=numcodecs.LZ4())),
             ("v2-i1-missing-chunk", 0, vol.astype("i1"), dict(compressor=None, fill_value=-3))]
    for name, mode, data, kwargs in cases:
        folder = os.path.join(tmp, name + ".zarr")
        chunks = (2, 3, 4) if data.ndim == 3 else (1, 2, 3, 5)
        z = zarr.open_array(folder, mode="w", shape=data.shape, chunks=chunks, dtype=data.dtype, **kwargs)
        z[...] = data
        files = zarr_folder(folder)
        if name == "v2-i1-missing-chunk":
            del files["1.1.1"]
        put("zarr", name, zarr_input(mode, files))
    folder = os.path.join(tmp, "ome-v2.zarr")
    group = zarr.open_group(folder, mode="w")
    axes = [{"name": "z", "type": "space", "unit": "micrometer"}, {"name": "y", "type": "space"},
            {"name": "x", "type": "space"}]
    datasets = []
    for level, data in enumerate([vol.astype("u1"), vol[::2, ::2, ::2].astype("u1")]):
        group.array(str(level), data, chunks=(2, 4, 5), compressor=numcodecs.Zlib(1))
        datasets.append({"path": str(level), "coordinateTransformations": [
            {"type": "scale", "scale": [2.0 ** level] * 3}, {"type": "translation", "translation": [1.0, 2.0, 3.0]}]})
    group.attrs["multiscales"] = [{"version": "0.4", "axes": axes, "datasets": datasets,
                                   "coordinateTransformations": [{"type": "scale", "scale": [1.0, 0.5, 0.5]}]}]
    files = zarr_folder(folder)
    put("zarr", "ome-v2", zarr_input(0, files))
    put("zarr", "ome-v2-level1", zarr_input(1, files))


def zarr_v3_meta(shape, dtype, chunk_shape, codecs, key=None, fill=0, names=None):
    meta = {"zarr_format": 3, "node_type": "array", "shape": list(shape), "data_type": dtype,
            "fill_value": fill,
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": list(chunk_shape)}},
            "chunk_key_encoding": key or {"name": "default", "configuration": {"separator": "/"}},
            "codecs": codecs}
    if names:
        meta["dimension_names"] = names
    return json.dumps(meta).encode()


def zarr_v3_seeds():
    """Zarr v3 and OME-Zarr 0.5, by hand (python-zarr 2 writes no v3): a codec each, transpose,
    crc32c, v2 chunk keys, and sharding with its index at the end (crc32c) or the start."""
    import numpy as np
    import numcodecs
    vol = (np.arange(3 * 4 * 5).reshape(3, 4, 5) * 7 % 251)
    le = {"name": "bytes", "configuration": {"endian": "little"}}
    blosc = {"name": "blosc", "configuration": {"cname": "lz4", "clevel": 5, "shuffle": "shuffle",
                                                "typesize": 2, "blocksize": 0}}
    chunk = (3, 4, 5)  # one chunk: the volume
    u2 = vol.astype("<u2").tobytes()
    put("zarr", "v3-bytes", zarr_input(0, {"zarr.json": zarr_v3_meta(vol.shape, "uint8", chunk, [le]),
                                           "c/0/0/0": vol.astype("u1").tobytes()}))
    put("zarr", "v3-blosc-names", zarr_input(0, {
        "zarr.json": zarr_v3_meta(vol.shape, "uint16", chunk, [le, blosc], names=["z", "y", "x"]),
        "c/0/0/0": numcodecs.Blosc("lz4", 5, numcodecs.Blosc.SHUFFLE).encode(u2)}))
    put("zarr", "v3-gzip-crc32c", zarr_input(0, {
        "zarr.json": zarr_v3_meta(vol.shape, "uint16", chunk, [le, {"name": "gzip", "configuration": {"level": 1}},
                                                               {"name": "crc32c"}]),
        "c/0/0/0": (lambda d: d + struct.pack("<I", crc32c(d)))(gzip.compress(u2, mtime=0))}))
    # transpose [2, 1, 0]: the chunk stored x slowest, big endian, zstd, v2 keys "0.0.0".
    put("zarr", "v3-transpose-zstd-big", zarr_input(0, {
        "zarr.json": zarr_v3_meta(vol.shape, "float32", chunk,
                                  [{"name": "transpose", "configuration": {"order": [2, 1, 0]}},
                                   {"name": "bytes", "configuration": {"endian": "big"}}, {"name": "zstd"}],
                                  key={"name": "v2"}, fill="NaN"),
        "0.0.0": numcodecs.Zstd(1).encode(np.ascontiguousarray(vol.T).astype(">f4").tobytes())}))
    put("zarr", "v3-lz4-missing-chunk", zarr_input(0, {
        "zarr.json": zarr_v3_meta(vol.shape, "int16", (2, 4, 5), [le, {"name": "lz4"}]),
        "c/0/0/0": numcodecs.LZ4().encode(vol[:2].astype("<i2").tobytes())}))
    # OME-Zarr 0.5: a group whose attributes hold the image, its level in s0.
    group = {"zarr_format": 3, "node_type": "group", "attributes": {"ome": {"version": "0.5", "multiscales": [
        {"axes": [{"name": n, "type": "space"} for n in "zyx"],
         "datasets": [{"path": "s0", "coordinateTransformations": [{"type": "scale", "scale": [3.0, 2.0, 1.0]}]}]}]}}}
    put("zarr", "ome-v3", zarr_input(0, {"zarr.json": json.dumps(group).encode(),
                                         "s0/zarr.json": zarr_v3_meta(vol.shape, "uint8", (2, 4, 5), [le]),
                                         "s0/c/0/0/0": vol[:2].astype("u1").tobytes(),
                                         "s0/c/1/0/0": np.pad(vol[2:], ((0, 1), (0, 0), (0, 0))).astype("u1").tobytes()}))
    for name, at_end, crc, inner_codec in [("v3-sharded-end-crc32c", True, True, {"name": "zstd"}),
                                           ("v3-sharded-start-blosc", False, False, blosc)]:
        inner = (2, 2, 3)
        per = (2, 2, 2)  # a shard of (4, 4, 6): the whole volume
        index_codecs = [le] + ([{"name": "crc32c"}] if crc else [])
        codecs = [{"name": "sharding_indexed", "configuration": {
            "chunk_shape": list(inner), "codecs": [le, inner_codec], "index_codecs": index_codecs,
            "index_location": "end" if at_end else "start"}}]
        index_bytes = 8 * 16 + (4 if crc else 0)
        payload, entries = b"", []
        for c in np.ndindex(*per):
            part = vol[tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, inner))]
            if c == (1, 1, 1):  # absent: the fill value
                entries.append((2 ** 64 - 1, 2 ** 64 - 1))
                continue
            block = np.zeros(inner, "<u2")
            block[tuple(slice(0, s) for s in part.shape)] = part
            raw = block.tobytes()
            encoded = numcodecs.Zstd(1).encode(raw) if at_end else \
                numcodecs.Blosc("lz4", 5, numcodecs.Blosc.SHUFFLE).encode(raw)
            entries.append(((0 if at_end else index_bytes) + len(payload), len(encoded)))
            payload += encoded
        index = b"".join(struct.pack("<QQ", o, n) for o, n in entries)
        index += struct.pack("<I", crc32c(index)) if crc else b""
        put("zarr", name, zarr_input(0, {"zarr.json": zarr_v3_meta(vol.shape, "uint16", (4, 4, 6), codecs),
                                         "c/0/0/0": payload + index if at_end else index + payload}))


def vdb_string(text):
    text = text.encode() if isinstance(text, str) else text
    return struct.pack("<I", len(text)) + text


def vdb_metadata(entries):
    """MetaMap::writeMeta: a count, then per entry name, type name, value size and value."""
    out = struct.pack("<I", len(entries))
    for name, type_, value in entries:
        out += vdb_string(name) + vdb_string(type_) + struct.pack("<I", len(value)) + value
    return out


def vdb_chunk(data, compression):
    """io::readData's framing: raw; or (zip, blosc) an int64 size, negative for raw bytes."""
    if compression & 1 and not compression & 4:
        packed = zlib.compress(data)
        return struct.pack("<q", len(packed)) + packed
    if compression & 5:
        return struct.pack("<q", -len(data)) + data  # blosc's uncompressed fallback
    return data


def vdb_tree(value_fmt, data_fmt, background, leaves, tiles, compression):
    """A 5-4-3 tree as OpenVDB writes it with mask compression (compression & 2): the topology
    (root; per root child its upper and lower node masks and values, all background and so
    none stored; the leaf mask) and the buffers (per leaf its mask and its active values, in
    data_fmt: "e" for half floats). leaves: {leaf origin: {voxel index: value}}, each leaf in a
    root child of its own; tiles: [(origin, value, active)] at the root."""
    assert compression & 2
    pack = lambda fmt, v: struct.pack("<" + fmt, *(v if isinstance(v, tuple) else (v,)))
    no_values = b"\0" + vdb_chunk(b"", compression)  # metadata byte 0, no active values
    topology = struct.pack("<i", 1) + pack(value_fmt, background)
    topology += struct.pack("<II", len(tiles), len(leaves))
    for origin, value, active in tiles:
        topology += struct.pack("<3i", *origin) + pack(value_fmt, value) + bytes([active])
    buffers = b""
    for origin in sorted(leaves):
        voxels = leaves[origin]
        upper, lower, leaf_mask = bytearray(4096), bytearray(512), bytearray(64)
        ux, uy, uz = [(c & 4095) >> 7 for c in origin]
        bit = (ux << 10) | (uy << 5) | uz
        upper[bit >> 3] |= 1 << (bit & 7)
        lx, ly, lz = [(c & 127) >> 3 for c in origin]
        bit = (lx << 8) | (ly << 4) | lz
        lower[bit >> 3] |= 1 << (bit & 7)
        for i in voxels:
            leaf_mask[i >> 3] |= 1 << (i & 7)
        topology += struct.pack("<3i", *[c & ~4095 for c in origin])
        topology += bytes(upper) + bytes(4096) + no_values + bytes(lower) + bytes(512) + no_values
        topology += bytes(leaf_mask)
        active = b"".join(pack(data_fmt, voxels[i]) for i in sorted(voxels))
        buffers += bytes(leaf_mask) + b"\0" + vdb_chunk(active, compression)
    return topology, buffers


UNIFORM_SCALE = vdb_string("UniformScaleMap") + struct.pack("<15d", *([1.0] * 12 + [0.5] * 3))


def vdb_grid(name, type_, tree, compression, grid_class="unknown"):
    """A grid's header (compression, metadata, transform) and its tree (topology, buffers)."""
    meta = vdb_metadata([("class", "string", grid_class.encode()), ("name", "string", name.encode()),
                         ("is_saved_as_half_float", "bool", b"\1" if type_.endswith("_HalfFloat") else b"\0")])
    header = struct.pack("<I", compression) + meta + UNIFORM_SCALE
    return header, tree


def vdb_file(grids, offsets=True, file_meta=()):
    """Archive::write: header, file metadata, grid count, then per grid its descriptor (name,
    type, instance parent, grid/block/end offsets) and the grid."""
    out = struct.pack("<qIIIb", 0x56444220, 224, 10, 0, 1 if offsets else 0)
    out += b"0123ABCD-4567-89ab-cdef-0123456789AB"[:36] + vdb_metadata(list(file_meta))
    out += struct.pack("<i", len(grids))
    for name, type_, (header, (topology, buffers)) in grids:
        out += vdb_string(name) + vdb_string(type_) + vdb_string("")
        grid_pos = len(out) + 24 if offsets else 0
        block_pos = grid_pos + len(header) + len(topology) if offsets else 0
        end_pos = block_pos + len(buffers) if offsets else 0
        out += struct.pack("<3q", grid_pos, block_pos, end_pos) + header + topology + buffers
    return out


def vdb_seeds():
    """Tiny VDB files (an upper node's two masks are 8 KiB, so each is about 10 KiB), all mask
    compressed: float with a root tile and file metadata, double zipped (mode 1: by name), int32
    with blosc framing beside an empty vec3s grid, half-float, and io::Stream (no grid offsets)."""
    leaf = {(0, 0, 0): {0: 1.5, 7: -2.0, 73: 3.25, 511: 0.5}}
    def grid(name, type_, fmt, compression, background=0.0, tiles=(), leaves=leaf, grid_class="unknown"):
        data_fmt = "e" if type_.endswith("_HalfFloat") else fmt
        tree = vdb_tree(fmt, data_fmt, background, leaves, list(tiles), compression)
        return name, type_, vdb_grid(name, type_, tree, compression, grid_class)
    float_grid = grid("density", "Tree_float_5_4_3", "f", 2, 0.0, [((4096, 0, 0), 2.0, 0)])
    put("vdb", "float-mask", b"\0" + vdb_file([float_grid], file_meta=[("creator", "string", b"fuzz")]))
    put("vdb", "double-zip", b"\1" + vdb_file([grid("density", "Tree_double_5_4_3", "d", 3, 3.0,
                                                    grid_class="level set")]))
    ints = {(8, 16, -8): {i: i for i in range(0, 512, 37)}}
    vectors = grid("velocity", "Tree_vec3s_5_4_3", "3f", 6, (0.0, 0.0, 0.0), leaves={})
    put("vdb", "int32-blosc-vec3s", b"\0" + vdb_file([vectors, grid("count", "Tree_int32_5_4_3", "i", 6, 0,
                                                                     leaves=ints)]))
    put("vdb", "half-float", b"\0" + vdb_file([grid("density", "Tree_float_5_4_3_HalfFloat", "f", 2)]))
    put("vdb", "stream", b"\0" + vdb_file([grid("density", "Tree_float_5_4_3", "f", 2)], offsets=False))


def tf_seeds():
    for name, spec in [("ramp", "ramp:0.2:0.8"), ("band-range", "band:0.3:0.5@0,255"),
                       ("points", "points:0,0;0.4,0.1;1,1"), ("bone", "bone"), ("vessels-range", "vessels@10,20")]:
        put("tf", name, b"\0" + spec.encode())
    preset = [{"Name": "fuzz", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 0, 0.5, 1, 0, 0, 1, 1, 1, 1],
               "Points": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}]
    put("tf", "preset-array", b"\1" + json.dumps(preset).encode())
    put("tf", "preset-object", b"\1" + json.dumps({"RGBPoints": [-10, 0, 0, 1, 10, 1, 1, 0]}).encode())


def tf2d_seeds():
    put("tf2d", "one-widget", json.dumps({"widgets": [{"value": [0.2, 0.6], "color": [1, 0.5, 0], "opacity": 0.3}]}))
    put("tf2d", "two-widgets-range", json.dumps({"widgets": [
        {"value": [0.1, 0.4], "gradient": [0, 20], "color": [1, 0, 0], "opacity": 0.5},
        {"value": [0.3, 0.9], "gradient": [5, 100], "color": [0, 0, 1], "opacity": 1}],
        "range": [0, 255], "gradientMax": 64}))


def camera_path_seeds():
    put("camera_path", "two", json.dumps({"keyframes": [
        {"time": 0, "eye": [0, 0, 5], "center": [0, 0, 0], "up": [0, 1, 0]},
        {"time": 2, "eye": [5, 0, 0], "center": [0, 0, 0], "up": [0, 1, 0], "fov": 45}]}))
    put("camera_path", "three", json.dumps({"keyframes": [
        {"time": -1, "eye": [1, 2, 3], "center": [0, 0, 0], "up": [0, 0, 1], "fov": 20},
        {"time": 0.5, "eye": [3, 2, 1], "center": [0.5, 0, 0], "up": [0, 0, 1]},
        {"time": 9, "eye": [-3, 2, 1], "center": [0, 0, 0.5], "up": [0, 1, 1], "fov": 60}]}))


def script_seeds():
    put("script", "every-key", json.dumps({"actions": [
        {"orbit": [10, 5]}, {"zoom": 1.2}, {"pan": [0.1, -0.1]}, {"reset": True}, {"fit": True},
        {"tf": "ramp:0.2:0.8"}, {"mode": "iso", "iso": 100}, {"method": "chebyshev"}, {"step": 0.5},
        {"region": 8}, {"wait": "final"}, {"wait": 3}, {"screenshot": "a.png"},
        {"screenshot": "b.png", "window": True}]}))
    put("script", "tf2d", json.dumps({"actions": [{"tf2d": "tf2d.json"}, {"mode": "dvr"}]}).encode() + DATA_MARKER +
        json.dumps({"widgets": [{"value": [0, 1], "color": [1, 1, 1], "opacity": 1}]}).encode())


def specs_seeds():
    for name, mode, text in [("size", 0, "512x384"), ("background", 1, "0.08,0.08,0.1"), ("lod-bias", 2, "-1.5"),
                             ("camera", 3, "eye=1,2,3,center=0,0,0,up=0,0,1,fov=40"), ("camera-partial", 3, "fov=10"),
                             ("orbit", 4, "30,20,2.5")]:
        put("specs", name, bytes([mode]) + text.encode())


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make_corpus.py BRICKRAY")
    with tempfile.TemporaryDirectory() as tmp:
        raw_seeds()
        nrrd_seeds()
        nifti_seeds()
        metaimage_seeds()
        tiff_seeds(tmp)
        vdb_seeds()
        zarr_v2_seeds(tmp)
        zarr_v3_seeds()
        brk_seeds(sys.argv[1], tmp)
        tf_seeds()
        tf2d_seeds()
        camera_path_seeds()
        script_seeds()
        specs_seeds()


if __name__ == "__main__":
    main()
