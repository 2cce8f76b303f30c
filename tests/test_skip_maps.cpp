// Skip maps: the GPU builder against the CPU builder exactly, and the CPU builder against the
// brute-force transform, on random and extreme occupancies; region min/max against brute force.
#include <algorithm>
#include <random>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/generators.h>
#include <brickray/core/error.h>
#include <brickray/core/transfer_function.h>
#include <brickray/raycast/gpu_skip_maps.h>
#include <brickray/raycast/streaming_render.h>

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
        request.method = SkipMethod::Bricks;
        maps.rebuild(request);
        EXPECT_EQ(GpuSkipMaps::download(maps.brickOccupancy()), c.occupancy)
            << c.name;  // bricks of 1 region
        request.method = SkipMethod::Chebyshev;
        maps.rebuild(request);
        EXPECT_EQ(GpuSkipMaps::download(maps.occupancy()), c.occupancy) << c.name;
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

/// Brute force of the per-brick map: a brick is occupied iff a region its voxels
/// [b * B, (b + 1) * B) overlap is (any R, finer or coarser than B).
std::vector<uint8_t> bruteBrickOccupancy(const std::vector<uint8_t>& regions, glm::ivec3 rdims,
                                         int R, glm::ivec3 bdims, int B) {
    std::vector<uint8_t> out;
    for (int z = 0; z < bdims.z; ++z)
        for (int y = 0; y < bdims.y; ++y)
            for (int x = 0; x < bdims.x; ++x) {
                uint8_t any = 0;
                for (int v = z * B; v < (z + 1) * B; ++v)
                    for (int u = y * B; u < (y + 1) * B; ++u)
                        for (int t = x * B; t < (x + 1) * B; ++t) {
                            glm::ivec3 r = glm::ivec3(t, u, v) / R;
                            if (glm::all(glm::lessThan(r, rdims)))
                                any |= regions[(size_t(r.z) * size_t(rdims.y) + size_t(r.y)) *
                                                   size_t(rdims.x) +
                                               size_t(r.x)];
                        }
                out.push_back(any);
            }
    return out;
}

TEST_F(GlTest, GpuMapsOfRegionsCoarserThanABrickEqualBruteForce) {
    // A bricked volume's grid at B coarsened to 2B and 4B against the grid brute-forced from
    // the dense volume at that R; the GPU maps built on it against brute-force occupancy,
    // distances and per-brick occupancy. Dims that neither B nor R divides.
    DenseVolume volume = generateDense(*makeGenerator("vessels", {75, 61, 43}));
    const int B = 4;
    BrickedVolume bricked = brickVolume(volume, B, 1);
    const glm::ivec3 bricks = bricked.layout.gridDims();
    TransferFunction tf = TransferFunction::parse("band:0.55:0.6");
    std::vector<glm::vec4> table = tf.sampleTable();
    float scale = 1.0f / 255.0f, offset = 0.0f;
    for (int R : {2 * B, 4 * B}) {
        SCOPED_TRACE("R " + std::to_string(R));
        RegionGrid grid = coarsenRegionGrid(computeRegionMinMax(bricked, B), R);
        RegionGrid brute = computeRegionMinMaxDense(volume, R);
        ASSERT_EQ(grid.dims, brute.dims);
        EXPECT_EQ(grid.minMax, brute.minMax);
        GpuSkipMaps maps(ShaderLibrary(), grid, bricks, B);
        SkipMapRequest request{SkipMethod::Bricks, false, 0.0f, table, scale, offset};
        for (bool iso : {false, true}) {
            request.iso = iso;
            request.isoValue = 150.0f;
            std::vector<uint8_t> occ =
                iso ? occupancyForIso(brute, 150.0f)
                    : occupancyFromMinMax(brute, alphaPrefixSum(table), scale, offset);
            size_t occupied = size_t(std::count(occ.begin(), occ.end(), 1));
            EXPECT_GT(occupied, 0u);
            EXPECT_LT(occupied, occ.size());
            request.method = SkipMethod::Bricks;
            maps.rebuild(request);
            EXPECT_EQ(GpuSkipMaps::download(maps.occupancy()), occ) << "iso " << iso;
            EXPECT_EQ(GpuSkipMaps::download(maps.brickOccupancy()),
                      bruteBrickOccupancy(occ, grid.dims, R, bricks, B))
                << "iso " << iso;
            request.method = SkipMethod::Chebyshev;
            maps.rebuild(request);
            EXPECT_EQ(GpuSkipMaps::download(maps.distance()),
                      chebyshevDistanceBruteForce(occ, grid.dims))
                << "iso " << iso;
            request.method = SkipMethod::ChebyshevAniso;
            maps.rebuild(request);
            for (int s = 0; s < 8; ++s)
                EXPECT_EQ(GpuSkipMaps::download(maps.octantDistance(s)),
                          chebyshevDistanceBruteForce(occ, grid.dims, s))
                    << "iso " << iso << " octant " << s;
        }
        EXPECT_EQ(maps.bytes(),
                  GpuSkipMaps::maxBytes(grid.dims, bricks) -
                      (GpuSkipMaps::bytesFor(grid.dims, bricks, SkipMethod::VoxelClassified) -
                       GpuSkipMaps::bytesFor(grid.dims, bricks, SkipMethod::None)));
    }
}

TEST_F(GlTest, SkipMapsRejectARegionSizeNeitherDividingNorAMultipleOfTheBrick) {
    RegionGrid grid(glm::ivec3(40), 8);
    EXPECT_THROW(GpuSkipMaps(ShaderLibrary(), grid, glm::ivec3(4), 12), InputError);
    EXPECT_NO_THROW(GpuSkipMaps(ShaderLibrary(), grid, glm::ivec3(10), 4));
    EXPECT_NO_THROW(GpuSkipMaps(ShaderLibrary(), grid, glm::ivec3(3), 16));
}

TEST_F(GlTest, OnlyTheBricksMethodBuildsTheBrickMap) {
    RegionGrid grid(glm::ivec3(40), 8);
    const glm::ivec3 bricks(10);
    GpuSkipMaps maps(ShaderLibrary(), grid, bricks, 4);
    for (SkipMethod m : {SkipMethod::None, SkipMethod::Occupancy, SkipMethod::Chebyshev,
                         SkipMethod::ChebyshevAniso, SkipMethod::Bricks}) {
        SkipMapRequest request;
        request.method = m;
        request.table = occupancyTable();
        maps.rebuild(request);
        EXPECT_EQ(bool(maps.brickOccupancy()), m == SkipMethod::Bricks) << skipMethodName(m);
    }
    // Each method's exact size, on a fresh builder (bytes() holds what was ever built).
    for (SkipMethod m : {SkipMethod::None, SkipMethod::Bricks, SkipMethod::Occupancy,
                         SkipMethod::Chebyshev, SkipMethod::ChebyshevAniso}) {
        GpuSkipMaps fresh(ShaderLibrary(), grid, bricks, 4);
        SkipMapRequest request;
        request.method = m;
        request.table = occupancyTable();
        fresh.rebuild(request);
        EXPECT_EQ(fresh.bytes(), GpuSkipMaps::bytesFor(grid.dims, bricks, m)) << skipMethodName(m);
    }
    EXPECT_GT(GpuSkipMaps::bytesFor(grid.dims, bricks, SkipMethod::Bricks),
              GpuSkipMaps::bytesFor(grid.dims, bricks, SkipMethod::Chebyshev));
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
