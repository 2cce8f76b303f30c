// Bricks a volume into a .brk file and reads it back: open any source the readers know (a file
// or gen:NAME:SIZE), brick it slab by slab with levels of detail, then describe what was stored.
//   example_brick_volume SOURCE OUT.brk
#include <cstdio>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>
#include <brickray/core/error.h>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: example_brick_volume SOURCE OUT.brk\n");
        return 2;
    }
    try {
        std::unique_ptr<brickray::VolumeSource> source = brickray::openVolumeSource(argv[1]);
        brickray::BrickingOptions options;  // 32^3 bricks, apron 1, zstd, max filter
        options.overwrite = true;
        brickray::BrickingResult result = brickray::brickVolumeToFile(*source, argv[2], options);

        brickray::BrkFile file(argv[2]);  // validates header, metadata and index checksums
        std::printf("%s: %d levels, %llu bytes from %llu source bytes\n", argv[2], result.levels,
                    static_cast<unsigned long long>(result.fileBytes),
                    static_cast<unsigned long long>(result.sourceBytes));
        for (int k = 0; k < file.levelCount(); ++k) {
            const brickray::BrkLevelInfo& l = file.metadata().levels[size_t(k)];
            glm::ivec3 d = file.desc(k).dims;
            std::printf("  level %d: %dx%dx%d, %llu data, %llu constant, %llu empty bricks\n", k,
                        d.x, d.y, d.z, static_cast<unsigned long long>(l.dataBricks),
                        static_cast<unsigned long long>(l.constantBricks),
                        static_cast<unsigned long long>(l.emptyBricks));
        }
    } catch (const brickray::Error& e) {
        std::fprintf(stderr, "example_brick_volume: %s\n", e.what());
        return 1;
    }
    return 0;
}
