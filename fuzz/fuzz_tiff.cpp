// libFuzzer harness: TIFF, one file (single or multi-page) or a folder of slices. Input: one
// mode byte, then the file. Even modes: written as input.tif; odd modes: split at kDataMarker
// into slices written as stack/000.tif, stack/001.tif, ... and the folder opened.
#include <cstdio>
#include <filesystem>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray::fuzz;
    if (size < 1) return 0;
    std::string_view rest = asText(data + 1, size - 1);
    clearScratch();
    if (!(data[0] & 1)) {
        openAndReadFirstSlab(writeScratch("input.tif", rest));
        return 0;
    }
    std::filesystem::create_directory(scratchDir() + "/stack");
    for (int slice = 0; !rest.empty() && slice < 16; ++slice) {
        auto [piece, after] = splitAt(rest, kDataMarker);
        char name[32];
        std::snprintf(name, sizeof name, "stack/%03d.tif", slice);
        writeScratch(name, piece);
        rest = after;
    }
    openAndReadFirstSlab(scratchDir() + "/stack");
    return 0;
}
