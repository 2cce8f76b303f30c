// libFuzzer harness: NIfTI-1 and NIfTI-2, plain and gzip. Input: one mode byte, then the file.
// Mode 0: written as input.nii; mode 1: gzipped by the harness and written as input.nii.gz (so
// that mutations of the header reach the gzip path); mode 2: written as input.nii.gz as it came
// (a corrupt or truncated stream).
#include <zlib.h>

#include <cstdlib>
#include <string>

#include "fuzz_util.h"

namespace {
std::string gzip(std::string_view bytes) {
    z_stream z{};
    if (deflateInit2(&z, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
    std::string out(deflateBound(&z, uLong(bytes.size())), '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    z.avail_in = uInt(bytes.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(out.size());
    if (deflate(&z, Z_FINISH) != Z_STREAM_END) std::abort();
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray::fuzz;
    if (size < 1) return 0;
    std::string_view file = asText(data + 1, size - 1);
    clearScratch();
    switch (data[0] % 3) {
        case 0:
            openAndReadFirstSlab(writeScratch("input.nii", file));
            break;
        case 1:
            openAndReadFirstSlab(writeScratch("input.nii.gz", gzip(file)));
            break;
        default:
            openAndReadFirstSlab(writeScratch("input.nii.gz", file));
            break;
    }
    return 0;
}
