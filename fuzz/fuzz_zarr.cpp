// libFuzzer harness: Zarr and OME-Zarr stores (v2 and v3, every compressor, sharding). A store
// is a folder, so one input describes its files. Input: one mode byte, then files separated by
// kDataMarker, each "NAME\n" and its bytes, written as store.zarr/NAME (folders made as the name
// asks: "0/zarr.json", "0/c/0/0/0", ".zarray", "0.0.0"); mutations reach the metadata JSON, the
// chunk and shard bytes and the names alike. A name outside [A-Za-z0-9._-/], with an empty or
// ".." part, or above 4 parts or 64 bytes is dropped (the input never writes outside its store).
// Mode bits 0-1: ReaderOptions::level; bits 2-3: channel - 1 (-1 to 2); bit 4: open the first
// file (where it is a top-level metadata file) instead of the folder. The store is opened
// through openVolumeSource, as the tools open it; then the first plane and the last plane's
// second half of rows (readStoredRows, banded bricking's path: edge chunks) are read, for a
// volume of at most kMaxVolumeVoxels (memory is a layer of chunks across the plane: the whole
// volume at most, fill-value chunks included, which a store legitimately claims in any size).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include "fuzz_util.h"

namespace {

namespace fs = std::filesystem;
using namespace brickray;

/// A layer of chunks is at most the volume: 64 MiB of f32 here.
constexpr size_t kMaxVolumeVoxels = size_t(1) << 24;
constexpr size_t kMaxFiles = 16;

/// A relative name made of safe parts (see the file note).
bool safeName(std::string_view name) {
    if (name.empty() || name.size() > 64 || name.front() == '/' || name.back() == '/') return false;
    int parts = 1;
    for (char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-' || c == '/';
        if (!ok) return false;
        parts += c == '/';
    }
    if (parts > 4) return false;
    for (size_t begin = 0; begin <= name.size();) {
        size_t end = std::min(name.find('/', begin), name.size());
        std::string_view part = name.substr(begin, end - begin);
        if (part.empty() || part == "." || part == "..") return false;
        begin = end + 1;
    }
    return true;
}

/// Writes `bytes` as store/name; false (nothing written) where a file or folder of the input
/// is in the way.
bool writeStoreFile(const fs::path& store, std::string_view name, std::string_view bytes) {
    const fs::path path = store / name;
    std::error_code error;
    fs::create_directories(path.parent_path(), error);
    if (error || fs::exists(path, error)) return false;
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    return bool(out);
}

/// The first plane (fuzz::readFirstSlab) and rows [Y/2, Y) of the last plane.
void readPlanes(VolumeSource& source) {
    const VolumeDesc desc = source.desc();
    const size_t plane = size_t(desc.dims.x) * size_t(desc.dims.y);
    if (desc.dims.x < 1 || desc.dims.y < 1 || desc.dims.z < 1 ||
        plane * size_t(desc.dims.z) > kMaxVolumeVoxels)
        return;
    fuzz::readFirstSlab(source);
    const int y0 = desc.dims.y / 2;
    std::vector<uint8_t> rows(size_t(desc.dims.y - y0) * size_t(desc.dims.x) *
                              voxelTypeSize(desc.type));
    source.readStoredRows(desc.dims.z - 1, 1, y0, desc.dims.y, rows.data());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray::fuzz;
    if (size < 1) return 0;
    const uint8_t mode = data[0];
    std::string_view rest = asText(data + 1, size - 1);
    clearScratch();
    const fs::path store = fs::path(scratchDir()) / "store.zarr";
    fs::create_directory(store);
    std::string first;
    for (size_t files = 0; !rest.empty() && files < kMaxFiles; ++files) {
        auto [file, after] = splitAt(rest, kDataMarker);
        rest = after;
        auto [name, bytes] = splitAt(file, "\n");
        if (!safeName(name) || !writeStoreFile(store, name, bytes)) continue;
        if (first.empty()) first = name;
    }
    ReaderOptions options;
    options.level = mode & 3;
    options.channel = ((mode >> 2) & 3) - 1;
    const bool openFile =
        (mode & 16) && (first == ".zarray" || first == ".zattrs" || first == "zarr.json");
    const std::string path = openFile ? (store / first).string() : store.string();
    expectOnlyErrors([&] {
        std::unique_ptr<VolumeSource> source = openVolumeSource(path, options);
        readPlanes(*source);
    });
    return 0;
}
