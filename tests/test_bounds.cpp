// Every resource bounded before it is spent (docs/RELIABILITY.md lists the checks): small
// malformed volumes and .brk files, each opened and read in a child process whose address
// space may grow by at most 256 MiB and which is killed after 10 s, must fail with one short
// printable line that names the file.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <xxhash.h>
#include <zlib.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <tuple>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "test_util.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kMemoryBudgetBytes = uint64_t(256) << 20;
constexpr int kDeadlineSeconds = 10;

// ---- running a body under the limits -------------------------------------------------------

/// How a body run by runLimited() ended: its kind ('E' brickray::Error, 'N' no exception,
/// 'M' std::bad_alloc, 'X' another exception, 'C' a crash, 'T' killed at the deadline) and the
/// exception's message.
struct Outcome {
    char kind = 'C';
    std::string message;
};

std::string describe(const Outcome& o) {
    const std::string kinds = "ENMXCT";
    const char* names[] = {"brickray::Error",      "no error", "std::bad_alloc",
                           "some other exception", "a crash",  "no end within 10 s"};
    return names[kinds.find(o.kind)] + (o.message.empty() ? "" : ": " + o.message);
}

/// The process's address-space size from /proc/self/status, in bytes (unused under ASan).
[[maybe_unused]] uint64_t addressSpaceBytes() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.starts_with("VmSize:")) return std::stoull(line.substr(7)) * 1024;
    return 0;
}

/// Runs `body` in a forked child whose address space may grow by kMemoryBudgetBytes (so any
/// larger allocation fails) and which is killed after kDeadlineSeconds.
Outcome runLimited(const std::function<void()>& body) {
    int fds[2];
    if (::pipe(fds) != 0) return {'C', "pipe failed"};
    pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
#if !defined(__SANITIZE_ADDRESS__)  // ASan reserves terabytes of shadow memory
        const rlimit limit{addressSpaceBytes() + kMemoryBudgetBytes, RLIM_INFINITY};
        ::setrlimit(RLIMIT_AS, &limit);
#endif
        std::string report = "N";
        try {
            body();
        } catch (const Error& e) {
            report = std::string("E") + e.what();
        } catch (const std::bad_alloc&) {
            report = "M";
        } catch (const std::exception& e) {
            report = std::string("X") + e.what();
        }
        _exit(::write(fds[1], report.data(), report.size()) < 0 ? 2 : 0);
    }
    ::close(fds[1]);
    std::string report;
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kDeadlineSeconds);
    for (char buffer[4096];;) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        pollfd p{fds[0], POLLIN, 0};
        if (left.count() <= 0 || ::poll(&p, 1, int(left.count())) == 0) {
            ::kill(pid, SIGKILL);
            report = "T";
            break;
        }
        ssize_t n = ::read(fds[0], buffer, sizeof(buffer));
        if (n <= 0) break;
        report.append(buffer, size_t(n));
    }
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (report.empty() || (report != "T" && !WIFEXITED(status))) return {'C', ""};
    return {report[0], report.substr(1)};
}

/// `body` fails, within the limits, with one short printable line that names `file` and holds
/// every one of `words`.
void expectCleanError(const std::function<void()>& body, const std::string& file,
                      std::initializer_list<std::string> words) {
    SCOPED_TRACE(file);
    Outcome o = runLimited(body);
    ASSERT_EQ(o.kind, 'E') << describe(o);
    const std::string& m = o.message;  // nothing printable() would escape, so no newline either
    EXPECT_EQ(printable(m, std::string::npos), m);
    EXPECT_LT(o.message.size(), 1000u) << "quoted text is not capped: " << o.message;
    EXPECT_NE(o.message.find(printable(file, std::string::npos)), std::string::npos) << o.message;
    for (const std::string& word : words)
        EXPECT_NE(o.message.find(word), std::string::npos)
            << "no '" << word << "' in " << o.message;
}

// ---- writing inputs ------------------------------------------------------------------------

/// This test's own folder under test::outputDir(), emptied.
std::string folder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    fs::path dir = fs::path(test::outputDir()) / "bounds" / info->name();
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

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
        expectCleanError([&] { openAndReadAll(dir + name); }, dir + name, {what});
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

// ---- .brk files that claim more than they hold ---------------------------------------------

/// A small .brk file's bytes, edited and resealed (checksums recomputed) by the tests.
struct BrkBytes {
    std::string bytes;

    template <typename T>
    T at(size_t offset) const {
        T value;
        std::memcpy(&value, bytes.data() + offset, sizeof(T));
        return value;
    }
    template <typename T>
    void put(size_t offset, const T& value) {
        std::memcpy(bytes.data() + offset, &value, sizeof(T));
    }
    brk::FileHeader header() const { return at<brk::FileHeader>(0); }
    /// Sets one metadata field (the metadata is the last section).
    void setMetadata(const char* key, const nlohmann::json& value) {
        brk::FileHeader h = header();
        auto metadata = nlohmann::json::parse(bytes.substr(h.metadataOffset, h.metadataSize));
        metadata[key] = value;
        std::string text = metadata.dump(1);
        bytes = bytes.substr(0, h.metadataOffset) + text;
        h.metadataSize = text.size(), h.fileSize = bytes.size();
        h.metadataChecksum = XXH3_64bits(text.data(), text.size());
        reseal(h);
    }
    /// Edits the record of level 0's first Data brick stored with `codec`.
    void editDataRecord(brk::Codec codec, const std::function<void(brk::BrickRecord&)>& edit) {
        auto level = at<brk::LevelEntry>(header().indexOffset);
        for (size_t i = 0; i < level.brickCount; ++i) {
            size_t offset = level.brickTableOffset + i * sizeof(brk::BrickRecord);
            auto r = at<brk::BrickRecord>(offset);
            if (r.kind != uint8_t(BrickKind::Data) || r.codec != uint8_t(codec)) continue;
            edit(r);
            put(offset, r);
            return reseal(header());
        }
        ADD_FAILURE() << "no Data brick stored with " << brk::codecName(codec);
    }
    void reseal(brk::FileHeader h) {
        h.indexChecksum = XXH3_64bits(bytes.data() + h.indexOffset, h.indexSize);
        h.headerChecksum = XXH3_64bits(&h, offsetof(brk::FileHeader, headerChecksum));
        put(0, h);
    }
};

/// gen:vessels bricked with `codec` and B = `brickSize` into `dir`; its bytes.
BrkBytes goodBrk(const std::string& dir, brk::Codec codec, int brickSize = 16) {
    std::unique_ptr<VolumeSource> source = openVolumeSource("gen:vessels:40");
    BrickingOptions o;
    o.brickSize = brickSize, o.codec = codec, o.syncToDisk = false;
    std::string path = dir + "/good_" + std::string(brk::codecName(codec)) + ".brk";
    brickVolumeToFile(*source, path, o);
    std::ifstream in(path, std::ios::binary);
    return {std::string((std::istreambuf_iterator<char>(in)), {})};
}

/// Writes `brk` to `path`: opening it and reading every brick must fail saying `what`.
void expectRefused(const BrkBytes& brk, const std::string& path, const std::string& what) {
    writeBytes(path, brk.bytes);
    expectCleanError(
        [&] {
            BrkFile file(path);
            for (int k = 0; k < file.levelCount(); ++k)
                for (size_t i = 0; i < file.layout(k).brickCount(); ++i) file.readBrick(k, i);
        },
        path, {what});
}

TEST(Bounds, BrkMetadataDimsBeyondTheIndexAreRefusedBeforeAllocating) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    brk.setMetadata("dims", {8388608, 8388608, 8});  // 2^40 regions of 8 bytes: 8 TiB
    expectRefused(brk, dir + "/dims.brk", "disagree on the dims");
}

TEST(Bounds, BrkBrickSizeBeyondTheFormatIsRefused) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    brk.setMetadata("brick_size", 1024);  // a 1026^3 decode buffer per Data brick
    expectRefused(brk, dir + "/brick_size.brk", "brick size 1024");
}

TEST(Bounds, BrkPayloadOffsetThatWrapsIsRefusedAtOpen) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    const uint64_t alignment = brk.header().payloadAlignment;
    // Aligned, and offset + size wraps past 2^64 to 16.
    brk.editDataRecord(brk::Codec::Zstd, [&](brk::BrickRecord& r) {
        r.payloadOffset = UINT64_MAX - alignment + 1, r.storedSize = uint32_t(alignment + 16);
    });
    expectRefused(brk, dir + "/wrap.brk", "is not a valid payload");
}

TEST(Bounds, BrkZstdFrameClaimingATerabyteIsRefusedBeforeDecoding) {
    std::string dir = folder();
    BrkBytes brk = goodBrk(dir, brk::Codec::Zstd);
    // A zstd frame: magic, single segment with an 8-byte content size of 2^40, one last RLE
    // block of 128 KiB.
    std::string frame = {'\x28', '\xb5', '\x2f', '\xfd', '\xe0'};
    for (int i = 0; i < 8; ++i) frame += char((uint64_t(1) << 40) >> (8 * i));
    frame += {'\x03', '\x00', '\x10', '\x00'};
    brk.editDataRecord(brk::Codec::Zstd, [&](brk::BrickRecord& r) {
        std::memcpy(brk.bytes.data() + r.payloadOffset, frame.data(), frame.size());
        r.storedSize = uint32_t(frame.size());
        r.checksum = XXH3_64bits(frame.data(), frame.size());
    });
    expectRefused(brk, dir + "/claim.brk", "claims 1099511627776 bytes");
}

TEST(Bounds, BrkPayloadTooSmallForItsBrickIsRefusedAtOpen) {
    std::string dir = folder();
    // LZ4 decodes at most 255 bytes per stored byte, zstd 32768: bricks of 18^3 and 66^3 bytes.
    for (auto [codec, brickSize] :
         {std::pair(brk::Codec::Lz4, 16), std::pair(brk::Codec::Zstd, 64)}) {
        BrkBytes brk = goodBrk(dir, codec, brickSize);
        brk.editDataRecord(codec, [&](brk::BrickRecord& r) {
            r.storedSize = 1;
            r.checksum = XXH3_64bits(brk.bytes.data() + r.payloadOffset, 1);
        });
        expectRefused(brk, dir + "/small_" + std::string(brk::codecName(codec)) + ".brk",
                      "cannot decode to the brick's");
    }
}

}  // namespace
}  // namespace brickray
