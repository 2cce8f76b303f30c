// libFuzzer harness: camera paths (CameraPath::readJson), sampled into frames as `render
// --camera-path` does, with the ray basis of every frame.
#include <brickray/core/camera.h>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray;
    using namespace brickray::fuzz;
    clearScratch();
    std::string path = writeScratch("path.json", asText(data, size));
    expectOnlyErrors([&] {
        CameraPath cameraPath = CameraPath::readJson(path);
        for (const Camera& camera : cameraPath.sample(7)) {
            cameraBasis(camera);
            camera.rayDirection(3, 2, 8, 6);
        }
    });
    return 0;
}
