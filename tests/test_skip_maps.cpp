// Skip maps: the GPU builder against the CPU builder exactly, and the CPU builder against the
// brute-force transform, on random and extreme occupancies; region min/max against brute force.
#include <random>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/generators.h>
#include <brickray/core/transfer_function.h>
#include <brickray/raycast/gpu_skip_maps.h>

#include "test_util.h"

namespace brickray {
namespace {

using test::GlTest;

/// A region grid whose occupancy under `occupancyTable()` is exactly `occupancy`.
RegionGrid gridFor(const std::vector<uint8_t>& occupancy, glm::ivec3 dims) {
    RegionGrid grid(dims, 1);
    for (size_t i = 0; i < occupancy.size(); ++i)
        grid.minMax[i] = occupancy[i] ? glm::vec2(1.0f) : glm::vec2(0.0f);
    return grid;
}

/// Alpha > 0 only in the last entry: value 1 is occupied, value 0 is not.
std::vector<glm::vec4> occupancyTable() {
    std::vector<glm::vec4> table(1024, glm::vec4(1, 1, 1, 0));
    table.back().a = 0.5f;
    return table;
}

std::vector<uint8_t> randomOccupancy(glm::ivec3 dims, double p, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> occ(size_t(dims.x) * size_t(dims.y) * size_t(dims.z));
    for (auto& o : occ) o = (rng() % 100000u) < uint32_t(p * 100000) ? 1 : 0;
    return occ;
}

struct Case {
    const char* name;
    glm::ivec3 dims;
    std::vector<uint8_t> occupancy;
};

std::vector<Case> cases() {
    std::vector<Case> c;
    c.push_back({"random-13x7x5", {13, 7, 5}, randomOccupancy({13, 7, 5}, 0.05, 1)});
    c.push_back({"random-dense-9x11x6", {9, 11, 6}, randomOccupancy({9, 11, 6}, 0.4, 2)});
    c.push_back({"random-sparse-31x17x23", {31, 17, 23}, randomOccupancy({31, 17, 23}, 0.002, 3)});
    std::vector<uint8_t> one(size_t(10 * 9 * 8), 0);
    one[(3 * 9 + 4) * 10 + 5] = 1;
    c.push_back({"one-occupied", {10, 9, 8}, one});
    c.push_back({"all-empty", {6, 5, 4}, std::vector<uint8_t>(120, 0)});
    c.push_back({"all-occupied", {6, 5, 4}, std::vector<uint8_t>(120, 1)});
    std::vector<uint8_t> line(300, 0);
    line[299] = 1;
    line[3] = 1;
    c.push_back({"beyond-255-1x300x1", {1, 300, 1}, line});
    c.push_back({"beyond-255-300x1x1", {300, 1, 1}, line});
    c.push_back({"beyond-255-1x1x300", {1, 1, 300}, line});
    c.push_back({"1xNx1", {1, 37, 1}, randomOccupancy({1, 37, 1}, 0.1, 4)});
    return c;
}

TEST(SkipMaps, CpuTransformEqualsBruteForce) {
    for (const Case& c : cases())
        for (int octant = -1; octant < 8; ++octant)
            EXPECT_EQ(chebyshevDistance(c.occupancy, c.dims, octant),
                      chebyshevDistanceBruteForce(c.occupancy, c.dims, octant))
                << c.name << " octant " << octant;
}

TEST(SkipMaps, DistancesAreClampedAt255) {
    std::vector<uint8_t> line(300, 0);
    line[299] = 1;
    std::vector<uint8_t> d = chebyshevDistance(line, {300, 1, 1});
    EXPECT_EQ(d[0], 255);
    EXPECT_EQ(d[44], 255);
    EXPECT_EQ(d[45], 254);
    EXPECT_EQ(d[299], 0);
    std::vector<uint8_t> ahead = chebyshevDistance(line, {300, 1, 1}, 1);  // only -x counts
    EXPECT_EQ(ahead[298], 255);
}

TEST_F(GlTest, GpuMapsEqualCpuMaps) {
    ShaderLibrary shaders;
    for (const Case& c : cases()) {
        RegionGrid grid = gridFor(c.occupancy, c.dims);
        GpuSkipMaps maps(shaders, grid, c.dims, 1);
        SkipMapRequest request;
        request.table = occupancyTable();
        request.method = SkipMethod::Chebyshev;
        maps.rebuild(request);
        EXPECT_EQ(GpuSkipMaps::download(maps.occupancy()), c.occupancy) << c.name;
        EXPECT_EQ(GpuSkipMaps::download(maps.brickOccupancy()), c.occupancy)
            << c.name;  // bricks of 1 region
        EXPECT_EQ(GpuSkipMaps::download(maps.distance()), chebyshevDistance(c.occupancy, c.dims))
            << c.name;
        request.method = SkipMethod::ChebyshevAniso;
        maps.rebuild(request);
        std::vector<uint8_t> stack = GpuSkipMaps::download(maps.octantStack());
        glm::ivec3 stackDims = maps.octantStack().size();
        for (int s = 0; s < 8; ++s) {
            std::vector<uint8_t> cpu = chebyshevDistance(c.occupancy, c.dims, s);
            EXPECT_EQ(GpuSkipMaps::download(maps.octantDistance(s)), cpu)
                << c.name << " octant " << s;
            // The stacked copy the ray caster reads holds the same map at s * stride.
            bool same = true;
            for (int z = 0; z < c.dims.z; ++z)
                for (int y = 0; y < c.dims.y; ++y)
                    for (int x = 0; x < c.dims.x; ++x) {
                        glm::ivec3 q = glm::ivec3(x, y, z) + s * maps.octantStride();
                        size_t i = (size_t(q.z) * size_t(stackDims.y) + size_t(q.y)) *
                                       size_t(stackDims.x) +
                                   size_t(q.x);
                        same &= stack[i] ==
                                cpu[(size_t(z) * size_t(c.dims.y) + size_t(y)) * size_t(c.dims.x) +
                                    size_t(x)];
                    }
            EXPECT_TRUE(same) << c.name << " stacked octant " << s;
        }
    }
}

TEST_F(GlTest, GpuOccupancyEqualsCpuOccupancy) {
    DenseVolume volume = generateDense(*makeGenerator("rock", {45, 37, 29}));
    BrickedVolume bricked = brickVolume(volume, 16, 1);
    RegionGrid grid = computeRegionMinMax(bricked, 8);
    TransferFunction tf = TransferFunction::parse("band:0.55:0.6");
    std::vector<glm::vec4> table = tf.sampleTable();
    float scale = 1.0f / 255.0f, offset = 0.0f;
    GpuSkipMaps maps(ShaderLibrary(), grid, bricked.layout.gridDims(), 16);
    SkipMapRequest request{SkipMethod::Chebyshev, false, 0.0f, table, scale, offset};
    maps.rebuild(request);
    std::vector<uint8_t> cpu = occupancyFromMinMax(grid, alphaPrefixSum(table), scale, offset);
    EXPECT_EQ(GpuSkipMaps::download(maps.occupancy()), cpu);
    size_t occupied = std::count(cpu.begin(), cpu.end(), 1);
    EXPECT_GT(occupied, 0u);
    EXPECT_LT(occupied, cpu.size());
    request.iso = true;
    request.isoValue = 150.0f;
    maps.rebuild(request);
    EXPECT_EQ(GpuSkipMaps::download(maps.occupancy()), occupancyForIso(grid, 150.0f));
}

TEST(RegionMinMax, BrickedEqualsBruteForce) {
    for (glm::ivec3 dims : {glm::ivec3(45, 37, 29), glm::ivec3(17, 1, 9), glm::ivec3(1, 1, 1)})
        for (int regionSize : {4, 8}) {
            DenseVolume volume = generateDense(*makeGenerator("vessels", dims));
            RegionGrid fromBricks = computeRegionMinMax(brickVolume(volume, 16, 1), regionSize);
            RegionGrid brute = computeRegionMinMaxDense(volume, regionSize);
            ASSERT_EQ(fromBricks.dims, brute.dims);
            EXPECT_EQ(fromBricks.minMax, brute.minMax) << dims.x << "x" << dims.y << "x" << dims.z;
        }
}

}  // namespace
}  // namespace brickray
