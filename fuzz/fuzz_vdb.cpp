// libFuzzer harness: OpenVDB files (the pre-check of bricking/src/readers/vdb_check.h, then
// OpenVDB's own read of the grid). Input: one mode byte, then the file, written as input.vdb.
// Mode 0: the first float, double or int32 grid; mode 1: the grid named "density" (the lookup
// by name, and an instance's parent).
#include <string>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray::fuzz;
    if (size < 1) return 0;
    brickray::ReaderOptions options;
    if (data[0] % 2 == 1) options.grid = "density";
    clearScratch();
    openAndReadFirstSlab(writeScratch("input.vdb", asText(data + 1, size - 1)), options);
    return 0;
}
