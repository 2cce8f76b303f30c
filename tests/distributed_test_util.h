// What the distributed-rendering suites share (test_distributed.cpp in one process, test_mpi.cpp
// under mpirun): the test volume, its view settings, one process's streamed frame, the frame
// in parts, and the comparisons.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <brickray/distributed/part_render.h>

#include "test_scene.h"
#include "test_util.h"

namespace brickray::test {

/// Odd dims that the brick size does not divide, thin vessels with empty space around. Every
/// process bricks it to a temporary of its own and renames it: the same bytes.
inline const BrkFile& distributedFile() {
    static BrkFile f(brickedFile("gen:vessels:50x37x43", 8, "distributed_vessels"));
    return f;
}

inline ResidencyOptions distributedOptions(Interpolation interp, uint64_t budget = 64ull << 20) {
    ResidencyOptions o;
    o.gpuBudget = budget;
    o.linearFilter = usesHardwareFilter(interp);
    return o;
}

/// A 40 x 40 view of the file, the isosurface at 45% of its value range.
inline RenderSettings distributedSettings(RenderMode mode, SkipMethod method,
                                          Interpolation interp) {
    RenderSettings s = rampSettings(interp, 40);
    s.mode = mode, s.method = method;
    const VolumeDesc& d = distributedFile().desc(0);
    s.isoValue = d.valueMin + 0.45 * (d.valueMax - d.valueMin);
    return s;
}

/// One process's frame, streamed until final under `o`.
inline PartResult wholeFrame(const RenderSettings& settings, const Camera& camera,
                             const ResidencyOptions& o) {
    const BrkFile& file = distributedFile();
    StreamingVolume v = openStreaming(file, std::make_shared<BrkFileReader>(file), settings, o);
    RenderSettings s = settings;
    s.regionSize = v.regionSize;
    StreamedFrame f = renderStreaming(*v.residency, raycaster(), v.maps.get(), camera, s, 100);
    EXPECT_TRUE(f.final);
    PartResult r;
    r.image = f.image, r.depth = f.depth, r.stats = f.stats, r.frames = f.frames;
    return r;
}

/// The frame as `parts` parts in this process (renderInParts).
inline PartResult framePartsInProcess(const RenderSettings& s, const Camera& camera,
                                      const ResidencyOptions& o, int parts, CompositeMode mode) {
    const BrkFile& file = distributedFile();
    return renderInParts(file, std::make_shared<BrkFileReader>(file), camera, s, o, parts, mode,
                         100, &raycaster());
}

/// Images and depths equal bit for bit.
inline void expectSameBits(const PartResult& a, const PartResult& b, const std::string& what) {
    ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size()) << what;
    size_t differing = 0;
    for (size_t i = 0; i < a.image.pixels.size(); ++i)
        differing += std::memcmp(&a.image.pixels[i], &b.image.pixels[i], sizeof(glm::vec4)) != 0;
    EXPECT_EQ(differing, 0u) << what << ": pixels that differ";
    ASSERT_EQ(a.depth.size(), b.depth.size()) << what;
    EXPECT_EQ(std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)), 0)
        << what << ": depth";
}

/// The largest difference of one channel.
inline double largestDifference(const Image& a, const Image& b) {
    double worst = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 4; ++c)
            worst = std::max(worst, double(std::abs(a.pixels[i][c] - b.pixels[i][c])));
    return worst;
}

}  // namespace brickray::test
