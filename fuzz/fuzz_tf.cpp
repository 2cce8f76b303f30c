// libFuzzer harness: transfer functions, the inline specs ("ramp:", "band:", "points:", names,
// "@LO,HI") and ParaView JSON presets. Input: one mode byte, then the spec (even modes) or the
// preset file's bytes (odd modes, written as preset.json). A function that parses is sampled
// and written back as a preset, as `render` and the viewer do with it.
#include <brickray/core/transfer_function.h>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray;
    using namespace brickray::fuzz;
    if (size < 1) return 0;
    std::string_view rest = asText(data + 1, size - 1);
    clearScratch();
    std::string spec = (data[0] & 1) ? writeScratch("preset.json", rest) : std::string(rest);
    expectOnlyErrors([&] {
        TransferFunction tf = TransferFunction::parse(spec);
        tf.sampleTable();
        tf.writeParaViewPreset(scratchDir() + "/saved.json", "fuzz");
        TransferFunction::readParaViewPreset(scratchDir() + "/saved.json").sampleTable();
    });
    return 0;
}
