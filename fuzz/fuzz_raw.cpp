// libFuzzer harness: the raw reader with a header to skip (ReaderOptions, --header-bytes).
// Input: 5 option bytes, then the file: type and byte order, dims x, y, z (1..16 each) and
// the header bytes to skip (0..255).
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray::fuzz;
    if (size < 5) return 0;
    static const char* const kTypes[] = {"u8", "u16", "i16", "f32"};
    brickray::ReaderOptions options;
    options.format = "raw";
    options.type = kTypes[data[0] & 3];
    options.endian = (data[0] & 4) ? "big" : "little";
    options.dims = {1 + data[1] % 16, 1 + data[2] % 16, 1 + data[3] % 16};
    options.headerBytes = data[4];
    clearScratch();
    openAndReadFirstSlab(writeScratch("input.raw", asText(data + 5, size - 5)), options);
    return 0;
}
