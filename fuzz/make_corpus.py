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
        brk_seeds(sys.argv[1], tmp)
        tf_seeds()
        tf2d_seeds()
        camera_path_seeds()
        script_seeds()
        specs_seeds()


if __name__ == "__main__":
    main()
