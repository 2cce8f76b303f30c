// The findings of the fuzz campaign (docs/RELIABILITY.md, "Fuzzing"), each checked on the input
// that found it, kept in fuzz/corpus/NAME/regress-*: the parser must answer with one line that
// names the file and the problem, an Error, not a crash or a stray exception type. (ctest's
// fuzz_replay_NAME also runs these inputs through the harnesses; this states what they expect.)
#include <sys/resource.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <brickray/bricking/readers.h>
#include <brickray/core/camera.h>
#include <brickray/core/error.h>
#include <brickray/core/transfer_function.h>
#include <brickray/raycast/transfer_function_2d.h>

#include "test_util.h"

namespace brickray {
namespace {

std::string readCorpusFile(const std::string& harness, const std::string& name) {
    std::ifstream in(std::string(BRICKRAY_SOURCE_DIR) + "/fuzz/corpus/" + harness + "/" + name,
                     std::ios::binary);
    EXPECT_TRUE(in) << harness << "/" << name;
    return {std::istreambuf_iterator<char>(in), {}};
}

// Writes `bytes` as `name` in the test's folder and returns the path.
std::string writeInput(const std::string& name, const std::string& bytes) {
    std::string dir = test::outputDir() + "/fuzz_findings";
    std::filesystem::create_directories(dir);
    std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

// `parse(path)` must throw an IoError of one line naming `path` and containing `words`.
void expectOneLineIoError(const std::string& path, const std::function<void()>& parse,
                          const std::string& words) {
    try {
        parse();
        ADD_FAILURE() << path << " was accepted";
    } catch (const IoError& e) {
        std::string message = e.what();
        EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
        EXPECT_NE(message.find(words), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

// Finding 1: a JSON number beyond double's range ("3e1008") made nlohmann::json throw
// out_of_range (406), which the JSON readers did not catch: std::terminate. The fuzz_tf input
// starts with its mode byte (1: a preset file).
TEST(FuzzFindings, NumberOverflowInParaViewPreset) {
    std::string path =
        writeInput("preset.json", readCorpusFile("tf", "regress-json-number-overflow").substr(1));
    expectOneLineIoError(
        path, [&] { TransferFunction::parse(path); }, "number overflow");
}

TEST(FuzzFindings, NumberOverflowIn2dTransferFunction) {
    std::string path =
        writeInput("tf2d.json", readCorpusFile("tf2d", "regress-json-number-overflow"));
    expectOneLineIoError(
        path, [&] { TransferFunction2D::readJson(path); }, "number overflow");
}

TEST(FuzzFindings, NumberOverflowInCameraPath) {
    std::string path =
        writeInput("path.json", readCorpusFile("camera_path", "regress-json-number-overflow"));
    expectOneLineIoError(
        path, [&] { CameraPath::readJson(path); }, "number overflow");
}

// The same files with the number in range parse: the error above is the number's, not the file's.
TEST(FuzzFindings, NumbersInRangeParse) {
    std::string preset =
        writeInput("preset-ok.json", R"({"RGBPoints": [-3e300, 0, 0, 0, 1e300, 1, 1, 1]})");
    EXPECT_EQ(TransferFunction::parse(preset).colors.size(), 2u);
    std::string path = writeInput("path-ok.json", R"({"keyframes": [{"time": 1e300,
        "eye": [0, 0, 5], "center": [0, 0, 0], "up": [0, 1, 0]}]})");
    EXPECT_EQ(CameraPath::readJson(path).keyframes().size(), 1u);
}

// This process's peak resident memory, in bytes.
size_t peakResidentBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return size_t(usage.ru_maxrss) * 1024;
}

// Finding 3: a 100-byte file with OpenVDB's magic (content detection sends it to openVdb) made
// OpenVDB's header reader allocate a 3.96 GB string before any read failed. The fuzz_nifti
// input starts with its mode byte (2: written as input.nii.gz as it came). The pre-check of the
// VDB structure refuses it before OpenVDB reads it: one line, and no growth of the peak
// resident memory anywhere near the 256 MiB a bad input under 1 MiB may cost (issue 15).
TEST(FuzzFindings, VdbHeaderLengthsAreBoundedByTheFile) {
    std::string path = writeInput("input.nii.gz",
                                  readCorpusFile("nifti", "regress-vdb-metadata-length").substr(1));
    const size_t peakBefore = peakResidentBytes();
    expectOneLineIoError(
        path, [&] { openVolumeSource(path); }, "OpenVDB");
    EXPECT_LT(peakResidentBytes() - peakBefore, size_t(256) << 20);
}

// fuzz_vdb's first finding: a zip chunk of an internal node's values that does not decompress.
// OpenVDB creates the node before reading its values and leaked it (264 KiB; LeakSanitizer in
// the asan build's fuzz_replay_vdb); the check decompresses the topology's chunks first. The
// input starts with its mode byte (1: the grid named "density").
TEST(FuzzFindings, VdbTopologyChunkThatDoesNotDecompress) {
    std::string path =
        writeInput("input.vdb", readCorpusFile("vdb", "regress-topology-chunk-leak").substr(1));
    ReaderOptions options;
    options.grid = "density";
    expectOneLineIoError(
        path, [&] { openVolumeSource(path, options); }, "do not decompress");
}

// Unpacks a fuzz_zarr input (a mode byte, then "NAME\n" and the bytes of each file, split by
// the harness's marker) into the store `name` of the test's folder and returns its path.
std::string writeZarrInput(const std::string& name, const std::string& input) {
    const std::string store = test::outputDir() + "/fuzz_findings/" + name;
    std::filesystem::remove_all(store);
    const std::string marker = "\n@@DATA@@\n";
    for (size_t begin = 1; begin <= input.size();) {
        const size_t end = std::min(input.find(marker, begin), input.size());
        const std::string file = input.substr(begin, end - begin);
        const size_t newline = file.find('\n');
        const std::filesystem::path path = store + "/" + file.substr(0, newline);
        std::filesystem::create_directories(path.parent_path());
        std::ofstream(path, std::ios::binary) << file.substr(newline + 1);
        begin = end + marker.size();
    }
    return store;
}

// Opens `path` and reads its first plane (the stores here are 5 x 4 voxels a plane).
void readFirstPlane(const std::string& path) {
    std::unique_ptr<VolumeSource> source = openVolumeSource(path);
    std::vector<float> plane(20);
    source->readSlab(0, 1, plane.data(), nullptr);
}

// fuzz_zarr's finding (found while writing the harness, kept as its regression): chunks of
// 1 GiB, the most a .zarray may declare, over a zlib chunk file of 4 bytes. The chunk's buffer
// was sized before decoding found the file short (1 GiB, zeroed); the file is now refused by
// its codec's ratio first, with no growth of the peak resident memory.
TEST(FuzzFindings, ZarrChunkLargerThanItsFileCanHold) {
    const std::string store =
        writeZarrInput("chunk.zarr", readCorpusFile("zarr", "regress-chunk-larger-than-its-file"));
    const size_t peakBefore = peakResidentBytes();
    expectOneLineIoError(
        store + "/0.0.0", [&] { readFirstPlane(store); },
        "zlib chunk of 4 bytes cannot hold the chunk's 1073741824 bytes");
    EXPECT_LT(peakResidentBytes() - peakBefore, size_t(256) << 20);
}

// fuzz_zarr's round 2: a sharded store's blosc chunk whose header names a codec libblosc does
// not know. Decompressing it failed, and the message was built from blosc_cbuffer_complib(),
// which returns nullptr for such a code: a null pointer appended to a string (SEGV).
TEST(FuzzFindings, ZarrBloscChunkOfAnUnknownCodec) {
    const std::string store =
        writeZarrInput("blosc.zarr", readCorpusFile("zarr", "regress-blosc-unknown-codec"));
    expectOneLineIoError(
        store + "/c/0/0/0 (chunk 0 of the shard)", [&] { readFirstPlane(store); }, "unknown codec");
}

}  // namespace
}  // namespace brickray
