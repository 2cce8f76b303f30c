// libFuzzer harness: NRRD, attached and detached. Input: the header (with its data attached),
// optionally followed by kDataMarker and the bytes of a detached data file, written beside it as
// data.raw (a header names it with "data file: data.raw").
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray::fuzz;
    auto [header, detached] = splitAt(asText(data, size), kDataMarker);
    clearScratch();
    if (!detached.empty()) writeScratch("data.raw", detached);
    openAndReadFirstSlab(writeScratch("input.nrrd", header));
    return 0;
}
