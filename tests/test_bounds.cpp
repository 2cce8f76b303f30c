// Every resource bounded before it is spent (docs/RELIABILITY.md lists the checks): small
// malformed volumes, each opened and read in a child process whose address space may grow by
// at most 256 MiB and which is killed after 10 s (bounds_test_util.h), must fail with one
// short printable line that names the file. The .brk files are test_bounds_brk.cpp's.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <tuple>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "bounds_test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;
using test::describe;
using test::expectCleanError;
using test::folder;
using test::Outcome;
using test::runLimited;
using test::writeBytes;

// ---- writing inputs ------------------------------------------------------------------------

constexpr int kGzip = 31, kZlib = 15;  ///< deflateInit2's windowBits for each wrapper

/// `bytes` deflated with a gzip or zlib wrapper.
std::string deflated(const std::string& bytes, int windowBits) {
    z_stream z{};
    deflateInit2(&z, 9, Z_DEFLATED, windowBits, 9, Z_DEFAULT_STRATEGY);
    std::string out(deflateBound(&z, uLong(bytes.size())), '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    z.avail_in = uInt(bytes.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(out.size());
    deflate(&z, Z_FINISH);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

std::string nrrdHeader(const std::string& sizes, const std::string& type,
                       const std::string& encoding, const std::string& extra = "") {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes +
           "\nencoding: " + encoding + "\n" + extra + "\n";
}

std::string metaHeader(const std::string& dimSize, bool compressed, const std::string& dataFile) {
    return "ObjectType = Image\nNDims = 3\nDimSize = " + dimSize +
           "\nElementType = MET_UCHAR\nCompressedData = " + (compressed ? "True" : "False") +
           "\nElementDataFile = " + dataFile + "\n";
}

/// A NIfTI-1 header (348 bytes + 4 bytes of extension flag) for u8 voxels of `dims`.
std::string niftiHeader(int16_t x, int16_t y, int16_t z) {
    std::string h(352, '\0');
    auto put = [&](size_t at, auto value) { std::memcpy(h.data() + at, &value, sizeof(value)); };
    put(0, int32_t(348));
    put(40, int16_t(3)), put(42, x), put(44, y), put(46, z);
    put(70, int16_t(2)), put(72, int16_t(8));  // datatype uint8, bitpix
    for (int i = 0; i < 4; ++i) put(76 + 4 * size_t(i), 1.0f);
    put(108, 352.0f);  // vox_offset
    std::memcpy(h.data() + 344, "n+1", 4);
    return h;
}

void openAndReadAll(const std::string& path, const ReaderOptions& options = {}) {
    std::unique_ptr<VolumeSource> source = openVolumeSource(path, options);
    VolumeDesc desc = source->desc();
    std::vector<float> plane(size_t(desc.dims.x) * size_t(desc.dims.y));
    for (int z = 0; z < desc.dims.z; ++z) source->readSlab(z, 1, plane.data(), nullptr);
}

// ---- the helper that makes file content quotable -------------------------------------------

TEST(Bounds, PrintableEscapesAndCaps) {
    EXPECT_EQ(printable("plain text"), "plain text");
    EXPECT_EQ(printable(std::string("a\nb\r\t\x01\x7f\xff", 8)), "a\\nb\\r\\t\\x01\\x7f\\xff");
    EXPECT_EQ(printable(std::string(200, 'x')), std::string(80, 'x') + "...");
    // An escape is never cut in half.
    EXPECT_EQ(printable(std::string(79, 'x') + "\x01", 80), std::string(79, 'x') + "...");
    EXPECT_EQ(printable(std::string(300, 'y'), std::string::npos), std::string(300, 'y'));
    EXPECT_EQ(IoError("a\nb", "bad\x1b[2J").what(), std::string("a\\nb: bad\\x1b[2J"));
}

TEST(Bounds, PrintableKeepsWellFormedUtf8AndEscapesTheRest) {
    // Paths people use: accents, micro signs, CJK, emoji (2, 3 and 4 bytes).
    const std::string path =
        "/data/Sch\xc3\xa4"
        "del \xc2\xb5"
        "CT/\xe9\xaa\xa8 \xf0\x9f\xa6\xb4.nii";
    EXPECT_EQ(printable(path), path);
    EXPECT_EQ(IoError(path, "x").what(), path + ": x");
    EXPECT_EQ(printable("\xc3("), "\\xc3(");                  // a lead byte without its tail
    EXPECT_EQ(printable("\xa4"), "\\xa4");                    // a tail byte alone
    EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
    EXPECT_EQ(printable("\xe0\x80\xaf"), "\\xe0\\x80\\xaf");  // overlong '/' in three bytes
    EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a UTF-16 surrogate
    EXPECT_EQ(printable("\xf4\x90\x80\x80"), "\\xf4\\x90\\x80\\x80");  // past U+10FFFF
    EXPECT_EQ(printable("\xc2\x85"), "\\xc2\\x85");                    // NEL, a C1 control
    EXPECT_EQ(printable("\xe9\xaa"), "\\xe9\\xaa");  // a sequence cut short at the end
    // A character is never cut in half by the cap.
    EXPECT_EQ(printable(std::string(79, 'x') + "\xc3\xa4", 80), std::string(79, 'x') + "...");
    EXPECT_EQ(printable(std::string(78, 'x') + "\xc3\xa4", 80), std::string(78, 'x') + "\xc3\xa4");
}

// ---- headers that declare more than the file holds -----------------------------------------

TEST(Bounds, HeaderDeclaring2To40VoxelsIsRefusedAtOpen) {
    std::string dir = folder();
    const std::string data = std::string(4096, '\x07'), huge = "1048576 1048576 1";
    // Compressed: more than deflate can inflate the stream to; plain: more than the file.
    const std::string inflate = "1032:1", tooShort = "too short";
    const std::tuple<std::string, std::string, std::string> files[] = {
        {"/gzip.nrrd", nrrdHeader(huge, "uchar", "gzip") + deflated(data, kGzip), inflate},
        {"/huge.nii.gz", deflated(niftiHeader(32767, 32767, 1024) + data, kGzip), inflate},
        {"/zlib.mha", metaHeader(huge, true, "LOCAL") + deflated(data, kZlib), inflate},
        {"/raw.nrrd", nrrdHeader(huge, "uchar", "raw") + data, tooShort},
        {"/huge.nii", niftiHeader(32767, 32767, 1024) + data, tooShort},
        {"/raw.mha", metaHeader(huge, false, "LOCAL") + data, tooShort}};
    for (const auto& [name, bytes, what] : files) {
        writeBytes(dir + name, bytes);
        const std::string path = dir + name;  // clang 14 cannot capture a structured binding
        expectCleanError([&] { openAndReadAll(path); }, path, {what});
    }
}

TEST(Bounds, UncompressedTiffLargerThanItsFileIsRefusedAtOpen) {
    // A little-endian TIFF of one uncompressed 60000 x 60000 u8 strip (3.6 GB) in 186 bytes.
    std::string path = folder() + "/huge.tif", tiff("II*\0\x08\0\0\0\x09\0", 10);
    auto entry = [&](uint16_t tag, uint16_t type, uint32_t value) {
        const uint32_t count = 1;
        char e[12];
        std::memcpy(e, &tag, 2), std::memcpy(e + 2, &type, 2);
        std::memcpy(e + 4, &count, 4), std::memcpy(e + 8, &value, 4);  // a SHORT in low bytes
        tiff.append(e, 12);
    };
    entry(256, 3, 60000), entry(257, 3, 60000);                  // width, height
    entry(258, 3, 8), entry(259, 3, 1), entry(262, 3, 1);        // 8 bits, none, grey
    entry(273, 4, 122), entry(277, 3, 1), entry(278, 4, 60000);  // strip at 122, 1 sample
    entry(279, 4, 3600000000u);                                  // strip bytes
    writeBytes(path, tiff + std::string(4 + 64, '\0'));          // no next IFD, 64 bytes
    expectCleanError([&] { openAndReadAll(path); }, path, {"uncompressed 60000x60000 slice"});
}

TEST(Bounds, VoxelBytesThatWrapAreRefused) {
    std::string dir = folder();
    // 2^30 x 2^30 x 2 doubles are 2^64 bytes: the size wraps to 0 in 64 bits.
    std::string nrrd = dir + "/wraps.nrrd";
    writeBytes(nrrd, nrrdHeader("1073741824 1073741824 2", "double", "raw") + "data");
    expectCleanError([&] { openAndReadAll(nrrd); }, nrrd, {"more than 2^64 bytes"});
    // 2^22 x 2^21 x 2^21 voxels: the count itself wraps to 0.
    std::string raw = dir + "/wraps.raw";
    writeBytes(raw, "data");
    ReaderOptions options;
    options.dims = {4194304, 2097152, 2097152}, options.type = "u8";
    expectCleanError([&] { openAndReadAll(raw, options); }, raw, {"too large"});
    std::string nifti = niftiHeader(1, 1, 1) + "data", path = dir + "/offset.nii";
    const float offset = 1e30f;  // a NIfTI-1 vox_offset that no uint64 can hold
    std::memcpy(nifti.data() + 108, &offset, 4);
    writeBytes(path, nifti);
    expectCleanError([&] { openAndReadAll(path); }, path, {"bad NIfTI vox_offset"});
}

TEST(Bounds, GzipNiftiThatInflatesPastItsVolumeIsReadOnlyAsFarAsItsVolume) {
    std::string path = folder() + "/bomb.nii.gz";
    std::string volume;
    for (int i = 0; i < 16 * 16 * 16; ++i) volume += char(i % 251);
    // The volume, then 32 gzip members of 16 MiB of zeros each: 512 MiB more, in under 1 MiB.
    std::string bytes = deflated(niftiHeader(16, 16, 16) + volume, kGzip);
    const std::string zeros = deflated(std::string(size_t(16) << 20, '\0'), kGzip);
    for (int i = 0; i < 32; ++i) bytes += zeros;
    ASSERT_LT(bytes.size(), size_t(1) << 20);
    writeBytes(path, bytes);
    Outcome o = runLimited([&] { openAndReadAll(path); });
    EXPECT_EQ(o.kind, 'N') << describe(o);
    std::vector<float> values(volume.size());
    openVolumeSource(path)->readSlab(0, 16, values.data(), nullptr);
    for (size_t i = 0; i < volume.size(); ++i) ASSERT_EQ(values[i], float(uint8_t(volume[i])));
}

// ---- files that are not regular files ------------------------------------------------------

/// A directory, a FIFO, /dev/zero and a link to it, as (name in a header, path, what it is).
struct NotAFile {
    std::string name, path, kind;
};
std::vector<NotAFile> notFiles(const std::string& dir) {
    fs::create_directory(dir + "/sub");
    EXPECT_EQ(::mkfifo((dir + "/fifo").c_str(), 0600), 0);
    fs::create_symlink("/dev/zero", dir + "/zero.raw");
    return {{"sub", dir + "/sub", "is a directory"},
            {"fifo", dir + "/fifo", "is a FIFO"},
            {"/dev/zero", "/dev/zero", "is a character device"},
            {"zero.raw", dir + "/zero.raw", "is a character device"}};
}

TEST(Bounds, DetachedNrrdDataFileThatIsNoRegularFileIsNamed) {
    std::string dir = folder();
    int n = 0;
    for (const NotAFile& f : notFiles(dir))
        for (const char* encoding : {"raw", "gzip"}) {
            std::string header = dir + "/h" + std::to_string(n++) + ".nhdr";
            writeBytes(header, nrrdHeader("16 16 16", "uchar", encoding, "data file: " + f.name));
            expectCleanError([&] { openAndReadAll(header); }, f.path, {f.kind, header});
        }
}

TEST(Bounds, DetachedMetaImageDataFileThatIsNoRegularFileIsNamed) {
    std::string dir = folder();
    int n = 0;
    for (const NotAFile& f : notFiles(dir))
        for (bool compressed : {false, true}) {
            std::string header = dir + "/h" + std::to_string(n++) + ".mhd";
            writeBytes(header, metaHeader("16 16 16", compressed, f.name));
            expectCleanError([&] { openAndReadAll(header); }, f.path, {f.kind, header});
        }
}

TEST(Bounds, FifoGivenAsTheVolumeDoesNotBlock) {
    std::string fifo = folder() + "/volume.nrrd";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    for (const char* format : {"", "nrrd", "nifti", "mhd", "raw", "vdb"}) {
        ReaderOptions options;
        options.format = format, options.dims = {16, 16, 16}, options.type = "u8";
        expectCleanError([&] { openAndReadAll(fifo, options); }, fifo, {"is a FIFO"});
    }
    expectCleanError([&] { BrkFile file(fifo); }, fifo, {"not a regular file"});
}

// fuzz_zarr's finding: a chunk shape of 1 GiB (the most .zarray may declare) over a chunk file
// of a few bytes sized the chunk's buffer, 1 GiB, before decoding found the file short. Each
// compressor's file is refused by what its header declares or its codec's ratio, before the
// buffer (a missing file would be the fill value, read with no buffer).
TEST(Bounds, ZarrChunkFileThatCannotHoldItsChunkIsRefusedBeforeItsBuffer) {
    const std::string dir = folder();
    const std::string lz4Claim("\x00\x00\x00\x40", 4);  // numcodecs' prefix: 2^30 bytes
    const std::string bloscClaim("\x02\x01\x01\x01\x00\x00\x00\x40\x00\x00\x01\x00\x10\x00\x00\x00",
                                 16);  // blosc's header: 2^30 bytes, 16 stored
    const std::tuple<std::string, std::string, std::string> chunks[] = {
        {"zlib", deflated(std::string(64, '\0'), kZlib), "1032 times"},
        {"gzip", deflated(std::string(64, '\0'), kGzip), "1032 times"},
        {"zstd", std::string("\x28\xb5\x2f\xfd\x00\x00\x01\x00\x00", 9), "32768 times"},
        {"lz4", lz4Claim + std::string(8, '\0'), "255 times"},
        {"blosc", bloscClaim, "32768 times"},
        {"null", std::string(100, '\0'), "not the chunk's 1073741824"}};
    for (const auto& [codec, bytes, what] : chunks) {
        const std::string store = dir + "/" + codec + ".zarr";
        fs::create_directories(store);
        const std::string compressor = codec == "null" ? "null" : "{\"id\": \"" + codec + "\"}";
        writeBytes(store + "/.zarray",
                   "{\"zarr_format\": 2, \"shape\": [3, 4, 5], \"chunks\": [1024, 1024, 1024], "
                   "\"dtype\": \"|u1\", \"order\": \"C\", \"compressor\": " +
                       compressor + "}");
        writeBytes(store + "/0.0.0", bytes);
        const std::string chunk = store + "/0.0.0", reason = what;  // clang 14: no binding capture
        expectCleanError([&] { openAndReadAll(store); }, chunk, {reason});
    }
}

TEST(Bounds, HeaderWithoutNewlinesIsReadOnlyToItsLimit) {
    std::string dir = folder();
    // 1 GiB without a newline (a sparse file: no disk is spent).
    for (std::string name : {"/endless.nhdr", "/endless.mhd"}) {
        std::string path = dir + name;
        writeBytes(path, name.ends_with("nhdr") ? "NRRD0004 " : "ObjectType = Image ");
        ASSERT_EQ(::truncate(path.c_str(), off_t(1) << 30), 0);
        expectCleanError([&] { openAndReadAll(path); }, path, {"header longer than"});
    }
}

// ---- file content quoted in messages -------------------------------------------------------

TEST(Bounds, QuotedFileContentIsEscapedAndCapped) {
    std::string dir = folder();
    const std::string binary = "\x01\x02\x1b[31m\x1b[2K\xff\xfe";
    struct Case {
        std::string path, bytes, words;
    };
    std::string niftiMagic = niftiHeader(16, 16, 16) + std::string(4096, '\0');
    std::memcpy(niftiMagic.data() + 344, "\x1b\x07\xff", 4);
    std::vector<Case> cases = {
        // The MetaImage header that once spilled raw binary over several lines.
        {dir + "/dims.mhd",
         "ObjectType = Image\nNDims = 3\nDimSize = 16 " + binary +
             " 16\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
         "bad DimSize value '\\x01\\x02\\x1b[31m\\x1b[2K\\xff\\xfe'"},
        {dir + "/type.mhd",
         "ObjectType = Image\nNDims = 3\nDimSize = 1 1 1\nElementType = MET_" +
             std::string(500, '\x7f') + "\nElementDataFile = LOCAL\nx",
         "unsupported type MET_\\x7f"},
        {dir + "/line.nrrd", "NRRD0004\n" + std::string(2000, '\x05') + "\n\n", "\\x05\\x05..."},
        {dir + "/type.nrrd", nrrdHeader("1 1 1", "\x1b]0;title\x07\rX", "raw") + "x",
         "unsupported type \\x1b]0;title\\x07\\rX"},
        {dir + "/name.nhdr", nrrdHeader("1 1 1", "uchar", "raw", "data file: \x1b[2Jx.raw"),
         "data file name '\\x1b[2Jx.raw'"},
        {dir + "/magic.nii", niftiMagic, "NIfTI magic '\\x1b\\x07\\xff'"},
    };
    for (const Case& c : cases) {
        writeBytes(c.path, c.bytes);
        expectCleanError([&] { openAndReadAll(c.path); }, c.path, {c.words});
    }
}

}  // namespace
}  // namespace brickray
