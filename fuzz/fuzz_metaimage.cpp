// libFuzzer harness: MetaImage, MHA (data attached) and MHD (data detached, plain or zlib).
// Input: the header and attached data, written as input.mha; or, with kDataMarker, the header
// written as input.mhd and what follows the marker as data.raw beside it
// ("ElementDataFile = data.raw").
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray::fuzz;
    auto [header, detached] = splitAt(asText(data, size), kDataMarker);
    clearScratch();
    if (detached.empty()) {
        openAndReadFirstSlab(writeScratch("input.mha", header));
    } else {
        writeScratch("data.raw", detached);
        openAndReadFirstSlab(writeScratch("input.mhd", header));
    }
    return 0;
}
