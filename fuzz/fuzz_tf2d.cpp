// libFuzzer harness: 2D transfer-function widget files (TransferFunction2D::readJson), sampled
// into their table as the renderers do.
#include <brickray/raycast/transfer_function_2d.h>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray;
    using namespace brickray::fuzz;
    clearScratch();
    std::string path = writeScratch("tf2d.json", asText(data, size));
    expectOnlyErrors([&] {
        TransferFunction2D tf = TransferFunction2D::readJson(path);
        VolumeDesc volume;
        volume.dims = {16, 16, 16};
        volume.valueMax = 255.0;
        glm::dvec2 range = transferRange2D(tf, volume);
        (void)range;
        alphaSummedArea(tf.sampleTable(gradientMax2D(tf, volume)));
    });
    return 0;
}
