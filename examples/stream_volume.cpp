// Streams a .brk file under a GPU memory budget and prints the residency report: the frames it
// took to reach a final image, what was read and uploaded, and the accounted GPU memory.
//   example_stream_volume FILE.brk BUDGET_MIB [OUT.png]
#include <cstdio>
#include <cstdlib>

#include <brickray/core/error.h>
#include <brickray/raycast/streaming_render.h>

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: example_stream_volume FILE.brk BUDGET_MIB [OUT.png]\n");
        return 2;
    }
    try {
        auto context = brickray::gl::Context::createHeadless();
        brickray::BrkFile file(argv[1]);
        brickray::RenderSettings settings;
        settings.width = settings.height = 256;
        settings.method = brickray::SkipMethod::Chebyshev;
        settings.transferFunction = brickray::TransferFunction::parse("default");
        brickray::ResidencyOptions options;
        options.gpuBudget = uint64_t(std::atof(argv[2]) * double(1 << 20));
        brickray::StreamingVolume volume = brickray::openStreaming(
            file, std::make_shared<brickray::BrkFileReader>(file), settings, options);
        settings.regionSize = volume.regionSize;
        brickray::GpuRaycaster raycaster;
        brickray::Camera camera = brickray::Camera::orbit(file.desc(0), 30, 20, 2.2);
        brickray::StreamedFrame frame = brickray::renderStreaming(
            *volume.residency, raycaster, volume.maps.get(), camera, settings, 100,
            [](const brickray::Image&, const brickray::ResidencyReport& r) {
                std::printf("frame %llu: %llu missing, %llu resident, %llu bytes read\n",
                            static_cast<unsigned long long>(r.frame),
                            static_cast<unsigned long long>(r.requests),
                            static_cast<unsigned long long>(r.bricksResident),
                            static_cast<unsigned long long>(r.bytesRead));
                return true;
            });
        const brickray::ResidencyTotals& t = volume.residency->totals();
        std::printf("%s after %d frames; %llu pool slots, peak %llu of %llu accounted GPU bytes\n",
                    frame.final ? "final" : "not final (coarser levels drawn)", frame.frames,
                    static_cast<unsigned long long>(volume.residency->capacity()),
                    static_cast<unsigned long long>(t.gpuPeakBytes),
                    static_cast<unsigned long long>(options.gpuBudget));
        if (argc > 3) brickray::writeImage(frame.image, argv[3]);
        return frame.final ? 0 : 3;
    } catch (const brickray::Error& e) {
        std::fprintf(stderr, "example_stream_volume: %s\n", e.what());
        return 1;
    }
}
