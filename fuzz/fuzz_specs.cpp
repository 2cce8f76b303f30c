// libFuzzer harness: the small specs of the command line: --size WxH, --camera
// eye=...,center=...,up=...,fov=..., --orbit AZ,EL,DIST, --background R,G,B and --lod-bias.
// Input: one mode byte choosing the spec, then its text. A camera that parses gets the ray
// basis and a ray, as rendering does.
#include <cstdlib>
#include <string>

#include <brickray/core/camera.h>

#include "fuzz_util.h"
#include "render_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace brickray;
    using namespace brickray::fuzz;
    if (size < 1) return 0;
    std::string text(asText(data + 1, size - 1));
    VolumeDesc volume;
    volume.dims = {64, 40, 20};
    volume.spacing = {1.0, 0.5, 2.0};
    expectOnlyErrors([&] {
        switch (data[0] % 5) {
            case 0:
                tools::parseSize(text);
                return;
            case 1:
                tools::parseColor(text);
                return;
            case 2:
                tools::lodFactor(std::strtod(text.c_str(), nullptr));
                return;
            default:
                break;
        }
        Camera camera = (data[0] % 5 == 3) ? tools::parseCamera(text, "", volume)
                                           : tools::parseCamera("", text, volume);
        cameraBasis(camera);
        camera.rayDirection(0, 0, 4, 4);
    });
    return 0;
}
