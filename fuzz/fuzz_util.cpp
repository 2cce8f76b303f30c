#include "fuzz_util.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

namespace brickray::fuzz {

namespace fs = std::filesystem;

namespace {
std::string makeScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "brickray-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) std::abort();
    static std::string removeAtExit;
    removeAtExit = pattern;
    std::atexit([] {
        std::error_code ignored;
        fs::remove_all(removeAtExit, ignored);
    });
    return pattern;
}
}  // namespace

const std::string& scratchDir() {
    static const std::string dir = makeScratchDir();
    return dir;
}

void reportError(const Error& error) {
    static const bool verbose = std::getenv("BRICKRAY_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "error: %s\n", error.what());
}

void clearScratch() {
    for (const fs::directory_entry& entry : fs::directory_iterator(scratchDir()))
        fs::remove_all(entry.path());
}

std::string writeScratch(const std::string& name, std::string_view bytes) {
    std::string path = scratchDir() + "/" + name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    if (!out) std::abort();  // the harness's own failure, not a finding in brickray
    return path;
}

std::pair<std::string_view, std::string_view> splitAt(std::string_view input,
                                                      std::string_view marker) {
    size_t at = input.find(marker);
    if (at == std::string_view::npos) return {input, {}};
    return {input.substr(0, at), input.substr(at + marker.size())};
}

void readFirstSlab(VolumeSource& source) {
    VolumeDesc desc = source.desc();
    size_t plane = size_t(desc.dims.x) * size_t(desc.dims.y);
    if (desc.dims.x < 1 || desc.dims.y < 1 || desc.dims.z < 1 || plane > kMaxPlaneVoxels) return;
    std::vector<float> values(plane);
    std::vector<uint8_t> active(plane);
    source.readSlab(0, 1, values.data(), active.data());
    if (source.sparse()) return;
    std::vector<uint8_t> stored(plane * voxelTypeSize(desc.type));
    source.readStoredSlab(0, 1, stored.data());
}

void openAndReadFirstSlab(const std::string& path, const ReaderOptions& options) {
    expectOnlyErrors([&] {
        std::unique_ptr<VolumeSource> source = openVolumeSource(path, options);
        readFirstSlab(*source);
    });
}

}  // namespace brickray::fuzz
