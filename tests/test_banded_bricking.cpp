// Bricking in bands of rows (BrickingOptions::memoryLimit and bandBricks, brk_writer.cpp): the
// same bricks as one pass of whole planes, numbered in index order, from sources that read
// rows and from sources that deliver only whole planes; a limit too small to work in is an
// error that says what would do; and the process stays under its limit.
#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

#include "format_test_util.h"
#include "test_util.h"

namespace brickray {
namespace {

using test::brickToFile;
using test::makeVolume;
using test::outPath;
using test::peakRssKiB;
using test::sameBits;

/// Every level of `a` and `b` holds the same bricks: the same records but for where a payload
/// lies, the same payloads, regions and region grids, and the same metadata.
void expectSameBricks(const std::string& a, const std::string& b) {
    BrkFile fa(a), fb(b);
    ASSERT_EQ(fa.levelCount(), fb.levelCount());
    const BrkMetadata &ma = fa.metadata(), &mb = fb.metadata();
    EXPECT_EQ(ma.histogram.counts, mb.histogram.counts);
    EXPECT_EQ(ma.histogram.min, mb.histogram.min);
    EXPECT_EQ(ma.histogram.max, mb.histogram.max);
    EXPECT_EQ(ma.desc.valueMin, mb.desc.valueMin);
    EXPECT_EQ(ma.desc.valueMax, mb.desc.valueMax);
    for (int k = 0; k < fa.levelCount(); ++k) {
        SCOPED_TRACE("level " + std::to_string(k));
        EXPECT_EQ(ma.levels[k].dataBricks, mb.levels[k].dataBricks);
        EXPECT_EQ(ma.levels[k].constantBricks, mb.levels[k].constantBricks);
        EXPECT_EQ(ma.levels[k].emptyBricks, mb.levels[k].emptyBricks);
        EXPECT_EQ(ma.levels[k].storedBytes, mb.levels[k].storedBytes);
        const size_t count = fa.layout(k).brickCount();
        ASSERT_EQ(count, fb.layout(k).brickCount());
        for (size_t i = 0; i < count; ++i) {
            const brk::BrickRecord &ra = fa.record(k, i), &rb = fb.record(k, i);
            ASSERT_EQ(ra.kind, rb.kind) << "brick " << i;
            ASSERT_TRUE(sameBits(ra.constant, rb.constant)) << "brick " << i;
            ASSERT_EQ(ra.codec, rb.codec) << "brick " << i;
            ASSERT_EQ(ra.storedSize, rb.storedSize) << "brick " << i;
            ASSERT_EQ(ra.checksum, rb.checksum) << "brick " << i;
            ASSERT_EQ(ra.regionBlock, rb.regionBlock) << "brick " << i;
            if (ra.kind != uint8_t(BrickKind::Data)) continue;
            ASSERT_EQ(fa.readBrick(k, i).payload, fb.readBrick(k, i).payload) << "brick " << i;
            auto ga = fa.dataBrickRegions(k, i), gb = fb.dataBrickRegions(k, i);
            ASSERT_EQ(ga.size(), gb.size());
            ASSERT_EQ(std::memcmp(ga.data(), gb.data(), ga.size_bytes()), 0) << "brick " << i;
        }
        RegionGrid ga = fa.regionGrid(k, ma.regionSize), gb = fb.regionGrid(k, mb.regionSize);
        ASSERT_EQ(ga.minMax.size(), gb.minMax.size());
        EXPECT_EQ(std::memcmp(ga.minMax.data(), gb.minMax.data(), ga.minMax.size() * 8), 0);
    }
}

/// The voxels of `v` as a raw file of its type, little- or big-endian.
std::string writeRaw(const DenseVolume& v, const std::string& name, bool bigEndian) {
    std::string path = outPath(name);
    std::ofstream out(path, std::ios::binary);
    const size_t size = voxelTypeSize(v.desc().type);
    std::vector<uint8_t> bytes(size);
    for (int z = 0; z < v.dims().z; ++z)
        for (int y = 0; y < v.dims().y; ++y)
            for (int x = 0; x < v.dims().x; ++x) {
                float f = v.at(x, y, z);
                switch (v.desc().type) {
                    case VoxelType::U8:
                        bytes[0] = uint8_t(f);
                        break;
                    case VoxelType::U16: {
                        uint16_t u = uint16_t(f);
                        std::memcpy(bytes.data(), &u, 2);
                        break;
                    }
                    case VoxelType::I16: {
                        int16_t i = int16_t(f);
                        std::memcpy(bytes.data(), &i, 2);
                        break;
                    }
                    case VoxelType::F32:
                        std::memcpy(bytes.data(), &f, 4);
                        break;
                }
                if (bigEndian) std::reverse(bytes.begin(), bytes.end());
                out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(size));
            }
    return path;
}

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

/// `bytes` as one gzip member.
std::string gzipped(const std::string& bytes) {
    z_stream z{};
    EXPECT_EQ(deflateInit2(&z, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(deflateBound(&z, uLong(bytes.size())), '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    z.avail_in = uInt(bytes.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(out.size());
    EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

const char* nrrdType(VoxelType type) {
    const char* names[] = {"uchar", "ushort", "short", "float"};  // VoxelType's order
    return names[int(type)];
}

struct Case {
    glm::ivec3 dims;
    VoxelType type;
    int brickSize, apron;
    brk::Codec codec;
};

// Odd sizes (a last band of one brick row, a last brick row cut short), every storage type
// and codec, aprons of 1 and 2, and bands of 2 and 3 (rounded up to 4) brick rows.
const Case kCases[] = {
    {{45, 37, 29}, VoxelType::U8, 8, 1, brk::Codec::None},
    {{53, 70, 41}, VoxelType::F32, 8, 2, brk::Codec::Zstd},
    {{40, 81, 23}, VoxelType::U16, 8, 1, brk::Codec::Lz4},
    {{33, 65, 17}, VoxelType::I16, 16, 1, brk::Codec::Zstd},
};

TEST(BandedBricking, BandsGiveTheBricksOfOnePass) {
    int n = 0;
    for (const Case& c : kCases) {
        DenseVolume v = makeVolume(c.dims, c.type, 7);
        BrickingOptions o;
        o.brickSize = c.brickSize, o.apron = c.apron, o.regionSize = 4, o.codec = c.codec;
        std::string whole = brickToFile(v, "whole" + std::to_string(n) + ".brk", o);
        for (int bands : {2, 3}) {
            SCOPED_TRACE("case " + std::to_string(n) + ", bands of " + std::to_string(bands));
            o.bandBricks = bands;
            // The test's source gives whole planes of floats only: the plane-by-plane path.
            std::string banded = brickToFile(v, "banded" + std::to_string(n) + ".brk", o);
            expectSameBricks(whole, banded);
            // A gzip NRRD reads rows too, restarting its decoder once per band.
            {
                std::string raw = writeRaw(v, "v" + std::to_string(n) + ".bytes", false);
                std::string nrrd = outPath("v" + std::to_string(n) + ".nrrd");
                std::string header = std::string("NRRD0004\ntype: ") + nrrdType(c.type) +
                                     "\ndimension: 3\nsizes: " + std::to_string(c.dims.x) + " " +
                                     std::to_string(c.dims.y) + " " + std::to_string(c.dims.z) +
                                     "\nendian: little\nencoding: gzip\n\n";
                std::ofstream(nrrd, std::ios::binary) << header << gzipped(readFile(raw));
                auto source = openVolumeSource(nrrd);
                std::string out = outPath("nrrd" + std::to_string(n) + ".brk");
                EXPECT_GT(brickVolumeToFile(*source, out, o).bandPasses, 0);
                expectSameBricks(whole, out);
            }
            // A raw file reads rows (DenseFileSource::readStoredRows), in either byte order.
            for (bool big : {false, true}) {
                ReaderOptions r;
                r.format = "raw", r.dims = c.dims, r.type = std::string(voxelTypeName(c.type));
                r.endian = big ? "big" : "little";
                std::string raw = writeRaw(v, "v" + std::to_string(n) + ".raw", big);
                auto source = openVolumeSource(raw, r);
                std::string out = outPath("raw" + std::to_string(n) + ".brk");
                BrickingResult result = brickVolumeToFile(*source, out, o);
                EXPECT_GT(result.bandPasses, BrkFile(out).levelCount());  // more bands than levels
                expectSameBricks(whole, out);
            }
        }
        ++n;
    }
}

TEST(BandedBricking, OnePassWhereTheLimitAllows) {
    DenseVolume v = makeVolume({45, 37, 29}, VoxelType::U8, 3);
    test::DenseSource source(v);
    BrickingResult result = brickVolumeToFile(source, outPath("fits.brk"), {});
    EXPECT_EQ(result.bandPasses, 0);
}

TEST(BandedBricking, ALimitTooSmallIsAnErrorThatSaysWhatWouldDo) {
    DenseVolume v = makeVolume({300, 200, 40}, VoxelType::F32, 3);
    test::DenseSource source(v);
    BrickingOptions o;
    o.memoryLimit = 1 << 20;  // 1 MiB: less than the process holds already
    std::string out = outPath("small.brk");
    try {
        brickVolumeToFile(source, out, o);
        ADD_FAILURE() << "bricked under 1 MiB";
    } catch (const InputError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find("300x200x40"), std::string::npos) << what;
        EXPECT_NE(what.find("raise --memory to at least"), std::string::npos) << what;
    }
    EXPECT_FALSE(std::filesystem::exists(out));
    for (const auto& entry :
         std::filesystem::directory_iterator(std::filesystem::path(out).parent_path()))
        EXPECT_EQ(entry.path().filename().string().rfind("small.brk", 0), std::string::npos)
            << "left behind: " << entry.path();
}

// A 96 MiB f32 raw whose one pass of whole planes needs about 180 MiB above the binary's own
// memory, bricked under a limit of the binary's own memory + 48 MiB: it stays under, and its
// bricks are those of one pass.
TEST(BandedBricking, TheProcessStaysUnderItsMemoryLimit) {
#ifdef BRICKRAY_SANITIZED
    GTEST_SKIP() << "sanitizer shadow memory makes RSS meaningless";
#endif
    const glm::ivec3 dims(512, 512, 96);
    std::string raw = outPath("wide.raw");
    {
        std::ofstream out(raw, std::ios::binary);
        std::vector<float> plane(size_t(dims.x) * size_t(dims.y));
        for (int z = 0; z < dims.z; ++z) {
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x)
                    plane[size_t(y) * dims.x + x] =
                        float(std::sin(0.05 * x) * std::cos(0.03 * y) * std::sin(0.04 * z));
            out.write(reinterpret_cast<const char*>(plane.data()),
                      std::streamsize(plane.size() * sizeof(float)));
        }
    }
    const long baseline = peakRssKiB({"--help"});  // the binary and its libraries
    const long limitMiB = baseline / 1024 + 48;
    auto brick = [&](const std::string& out, long memoryMiB) {
        return peakRssKiB({"brick", "--quiet", "--no-sync", "--force", "--dims", "512,512,96",
                           "--type", "f32", "--memory", std::to_string(memoryMiB), raw, out});
    };
    const std::string whole = outPath("whole.brk"), banded = outPath("banded.brk");
    long onePass = brick(whole, 0), bands = brick(banded, limitMiB);
    std::printf("[ memory ] baseline %ld KiB, one pass %ld KiB, limit %ld MiB, bands %ld KiB\n",
                baseline, onePass, limitMiB, bands);
    EXPECT_GT(onePass, limitMiB * 1024) << "one pass fits the limit: the test shows nothing";
    EXPECT_LE(bands, limitMiB * 1024);
    expectSameBricks(whole, banded);
}

}  // namespace
}  // namespace brickray
