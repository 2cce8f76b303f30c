// Renders one image of a generated volume on the GPU: generate, brick, upload, ray cast, write.
#include <cstdio>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/generators.h>
#include <brickray/core/error.h>
#include <brickray/raycast/gpu_raycaster.h>

int main(int argc, char** argv) {
    const char* out = argc > 1 ? argv[1] : "example.png";
    try {
        auto context = brickray::gl::Context::createHeadless();
        brickray::DenseVolume volume =
            brickray::generateDense(*brickray::makeGenerator("shell", {96, 96, 96}));
        brickray::GpuBrickedVolume gpu = brickray::uploadAll(brickray::brickVolume(volume, 32, 1));
        brickray::RenderSettings settings;
        settings.width = settings.height = 256;
        settings.transferFunction = brickray::TransferFunction::parse("default");
        brickray::GpuRaycaster raycaster;
        brickray::Image image =
            raycaster.render(gpu, brickray::Camera::orbit(volume.desc(), 30, 20, 2.2), settings);
        brickray::writeImage(image, out);
        std::printf("%s\n", out);
    } catch (const brickray::Error& e) {
        std::fprintf(stderr, "example_render_image: %s\n", e.what());
        return 1;
    }
    return 0;
}
