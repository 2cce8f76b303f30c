// The sparse page table (page_directory.h, page_table.h) against a flat table of the same
// entries: the host mirror after any edits and compaction, what the shader's br_pageLookup reads
// for every entry, and images of a mostly empty volume, bit for bit against the dense volume.
#include <cstdio>
#include <cstring>
#include <map>
#include <random>

#include <br_shared.h>
#include <brickray/core/shader.h>
#include <brickray/raycast/streaming_render.h>
#include <brickray/residency/page_table.h>
#include <brickray/residency/pool_plan.h>

#include "test_scene.h"
#include "test_util.h"
#include "vdb_test_grids.h"

namespace brickray {
namespace {

using test::GlTest;

/// Two levels as the stacked table holds them: level 1 from the first multiple of P past level 0.
std::vector<PageExtent> twoLevels(int edge) {
    glm::ivec3 g0(37, 21, 19), g1(19, 11, 10);
    return {{g0, 0}, {g1, roundUpTo(g0.z, edge)}};
}

/// The oracle: every entry of every level in one flat array, as the flat table held them.
struct FlatTable {
    std::vector<PageExtent> levels;
    std::vector<std::vector<uint32_t>> entries;
    FlatTable(std::vector<PageExtent> l, uint32_t fill) : levels(std::move(l)) {
        for (const PageExtent& e : levels)
            entries.emplace_back(size_t(e.grid.x) * size_t(e.grid.y) * size_t(e.grid.z), fill);
    }
    uint32_t& at(size_t k, glm::ivec3 b) {
        glm::ivec3 g = levels[k].grid;
        return entries[k][(size_t(b.z) * size_t(g.y) + size_t(b.y)) * size_t(g.x) + size_t(b.x)];
    }
    /// Calls f(level, brick in the level, stacked page coordinates) for every entry.
    template <typename F>
    void forEach(F f) {
        for (size_t k = 0; k < levels.size(); ++k)
            for (int z = 0; z < levels[k].grid.z; ++z)
                for (int y = 0; y < levels[k].grid.y; ++y)
                    for (int x = 0; x < levels[k].grid.x; ++x)
                        f(k, glm::ivec3(x, y, z), glm::ivec3(x, y, z + levels[k].pageZ));
    }
};

/// Edits a sparse and a flat table alike: Missing ids in a box of each level, a Constant slab,
/// resident entries at random, and `extra` random entries of every kind.
void edit(PageDirectory& sparse, FlatTable& flat, uint32_t seed, int extra) {
    std::mt19937 rng(seed);
    auto put = [&](size_t k, glm::ivec3 b, uint32_t e) {
        flat.at(k, b) = e;
        sparse.set(b + glm::ivec3(0, 0, flat.levels[k].pageZ), e);
    };
    uint32_t id = 0;
    flat.forEach([&](size_t k, glm::ivec3 b, glm::ivec3) {
        if (glm::all(glm::lessThan(b, glm::ivec3(5, 4, 3))))
            put(k, b, PageTable::missingEntry(id++));
        if (k == 0 && b.x >= 20 && b.y < 16 && b.z < 16) put(k, b, PageTable::constantEntry(3));
    });
    for (int i = 0; i < extra; ++i) {
        size_t k = rng() % flat.levels.size();
        glm::ivec3 g = flat.levels[k].grid;
        glm::ivec3 b(int(rng() % uint32_t(g.x)), int(rng() % uint32_t(g.y)),
                     int(rng() % uint32_t(g.z)));
        uint32_t kinds[] = {PageTable::constantEntry(uint32_t(rng() % 4)), PageTable::emptyEntry(),
                            PageTable::residentEntry({int(rng() % 1024), int(rng() % 7), 3}),
                            PageTable::missingEntry(uint32_t(rng() % 1000), rng() % 2 == 0)};
        put(k, b, kinds[rng() % 4]);
    }
}

/// Blocks of the oracle whose entries are not all one Empty or Constant entry.
size_t differingBlocks(FlatTable& flat, int edge) {
    size_t count = 0;
    for (size_t k = 0; k < flat.levels.size(); ++k) {
        glm::ivec3 g = flat.levels[k].grid, blocks = (g + edge - 1) / edge;
        for (int bz = 0; bz < blocks.z; ++bz)
            for (int by = 0; by < blocks.y; ++by)
                for (int bx = 0; bx < blocks.x; ++bx) {
                    glm::ivec3 lo = glm::ivec3(bx, by, bz) * edge, hi = glm::min(lo + edge, g);
                    uint32_t first = flat.at(k, lo);
                    bool differ = PageDirectory::isStored(first);
                    for (int z = lo.z; z < hi.z; ++z)
                        for (int y = lo.y; y < hi.y; ++y)
                            for (int x = lo.x; x < hi.x; ++x)
                                differ |= flat.at(k, {x, y, z}) != first;
                    count += differ ? 1 : 0;
                }
    }
    return count;
}

TEST(PageDirectory, HoldsWhatAFlatTableHoldsAndStoresOnlyBlocksThatDiffer) {
    for (int edge : {4, 16}) {
        uint32_t fill = PageTable::constantEntry(0);
        PageDirectory sparse(twoLevels(edge), fill, edge);
        FlatTable flat(twoLevels(edge), fill);
        EXPECT_EQ(sparse.blockCount(), 0u);
        edit(sparse, flat, 7u + uint32_t(edge), 300);
        for (bool compacted : {false, true}) {
            if (compacted) sparse.compact();
            flat.forEach([&](size_t k, glm::ivec3 b, glm::ivec3 p) {
                ASSERT_EQ(sparse.get(p), flat.at(k, b)) << "edge " << edge << " level " << k;
            });
        }
        EXPECT_FALSE(sparse.grew());
        EXPECT_EQ(sparse.blockCount(), differingBlocks(flat, edge)) << "edge " << edge;
        // A stored block set back to one entry becomes uniform again at the next compact().
        flat.forEach([&](size_t k, glm::ivec3 b, glm::ivec3 p) {
            flat.at(k, b) = fill;
            sparse.set(p, fill);
        });
        EXPECT_TRUE(sparse.compact());
        EXPECT_EQ(sparse.blockCount(), 0u);
    }
}

class PageTableGpu : public GlTest {
  protected:
    /// br_pageLookup at every entry of `flat`, against it.
    void expectShaderReads(FlatTable& flat, const PageTable& table) {
        std::vector<glm::uvec4> probes;
        std::vector<uint32_t> expected;
        flat.forEach([&](size_t k, glm::ivec3 b, glm::ivec3 p) {
            probes.push_back(glm::uvec4(glm::uvec3(p), 0u));
            expected.push_back(flat.at(k, b));
        });
        shared::BrRenderParams params{};
        gl::Buffer paramBuffer(sizeof params, &params);
        paramBuffer.bindUniform(shared::BR_BIND_PARAMS);
        table.bind();
        test::runProbes("test_page_lookup.comp", probes.data(), probes.size(), sizeof probes[0]);
        size_t wrong = 0;
        for (size_t i = 0; i < probes.size(); ++i) wrong += probes[i].w != expected[i] ? 1 : 0;
        EXPECT_EQ(wrong, 0u) << "of " << probes.size() << " entries";
    }
};

TEST_F(PageTableGpu, TheShaderReadsEveryEntryTheHostHolds) {
    const int edge = shared::BR_PAGE_BLOCK;
    uint32_t fill = PageTable::constantEntry(0);
    PageDirectory sparse(twoLevels(edge), fill, edge);
    FlatTable flat(twoLevels(edge), fill);
    edit(sparse, flat, 11u, 200);
    PageTable table(std::move(sparse));
    table.sync();
    EXPECT_GT(table.entries().blockCount(), 1u);
    EXPECT_EQ(table.bytes(), PageTable::bytesFor(table.entries()));
    expectShaderReads(flat, table);
    // Edits inside stored blocks upload those blocks; an edit in a uniform block stores it, and
    // the atlas is made again.
    std::mt19937 rng(5);
    for (int round = 0; round < 2; ++round) {
        size_t before = table.entries().blockCount();
        for (int i = 0; i < 40; ++i) {
            glm::ivec3 b(int(rng() % 5), int(rng() % 4), int(rng() % 3));
            flat.at(0, b) = PageTable::residentEntry({i, round, 1});
            table.set(b, flat.at(0, b));
        }
        if (round == 1) {
            // The first uniform block of level 0 gets a Missing entry: it is stored.
            glm::ivec3 b(-1);
            flat.forEach([&](size_t k, glm::ivec3 at, glm::ivec3) {
                if (k == 0 && b.x < 0 &&
                    !PageDirectory::isStored(table.entries().directoryEntry(at / edge)))
                    b = at;
            });
            ASSERT_GE(b.x, 0);
            flat.at(0, b) = PageTable::missingEntry(999);
            table.set(b, flat.at(0, b));
        }
        table.sync();
        EXPECT_EQ(table.entries().blockCount(), before + size_t(round)) << "round " << round;
        EXPECT_EQ(table.entries().blockCount(), differingBlocks(flat, edge));
        EXPECT_EQ(table.bytes(), PageTable::bytesFor(table.entries()));
        expectShaderReads(flat, table);
    }
}

/// A 320x320x48 box at B = 8 (40x40x6 bricks): a sphere in one corner, a constant
/// slab in the opposite one, background elsewhere.
DenseVolume mostlyEmpty() {
    DenseVolume v({320, 320, 48}, VoxelType::U8);
    for (int z = 0; z < 48; ++z)
        for (int y = 0; y < 320; ++y)
            for (int x = 0; x < 320; ++x) {
                float r = glm::length(glm::vec3(x, y, z) - glm::vec3(40.5f, 40.5f, 24.0f));
                float value = r < 20.0f ? 255.0f * (1.0f - r / 20.0f) : 0.0f;
                if (x >= 272 && y >= 272) value = 120.0f;
                v.at(x, y, z) = value;
            }
    v.updateValueRange();
    return v;
}

/// The flat table of a bricked volume's kinds: one entry per distinct constant, Missing per Data.
FlatTable flatOf(const BrickedVolume& bricked) {
    FlatTable flat({{bricked.layout.gridDims(), 0}}, PageTable::emptyEntry());
    std::map<uint32_t, uint32_t> constants;
    for (size_t i = 0; i < bricked.bricks.size(); ++i) {
        const Brick& b = bricked.bricks[i];
        uint32_t bits;
        std::memcpy(&bits, &b.constant, sizeof bits);
        uint32_t index = constants.emplace(bits, uint32_t(constants.size())).first->second;
        flat.at(0, bricked.layout.brickCoord(i)) = b.kind == BrickKind::Data
                                                       ? PageTable::missingEntry(uint32_t(i))
                                                       : PageTable::constantEntry(index);
    }
    return flat;
}

TEST_F(PageTableGpu, AMostlyEmptyVolumeStoresFewBlocksAndDrawsTheDenseImage) {
    DenseVolume volume = mostlyEmpty();
    Camera camera = Camera::orbit(volume.desc(), 30, 35, 1.6);
    RenderSettings s;
    s.width = s.height = 96;
    s.stepVoxels = 0.5;
    s.transferFunction = TransferFunction::parse("points:0,0;0.3,0.05;0.6,0.3;1,0.9");
    BrickedVolume bricked = brickVolume(volume, 8, 1);
    FlatTable flat = flatOf(bricked);
    size_t stored = differingBlocks(flat, shared::BR_PAGE_BLOCK);
    // The sphere's bricks in one block, the slab's edge in another (the background, and the
    // slab's interior if it fills a block, are uniform blocks of one Constant entry each).
    EXPECT_EQ(stored, 2u);
    const size_t edge = size_t(shared::BR_PAGE_BLOCK);
    size_t across = (40 + edge - 1) / edge, deep = (6 + edge - 1) / edge;
    for (Interpolation interp : {Interpolation::Nearest, Interpolation::LinearExact}) {
        s.interpolation = interp;
        GpuBrickedVolume gpu = uploadAll(bricked, {usesHardwareFilter(interp), 3});
        EXPECT_EQ(gpu.pageTable->entries().blockCount(), stored);
        // The directory and an atlas of 2x1 blocks, against 40 * 40 * 6 flat entries.
        EXPECT_EQ(gpu.pageTable->bytes(), (across * across * deep + 2 * edge * edge * edge) * 4);
        EXPECT_LT(gpu.pageTable->bytes(), size_t(40 * 40 * 6) * 4u);
        Image sparse = test::raycaster().render(gpu, camera, s);
        GpuDenseVolume dense = uploadDense(volume, usesHardwareFilter(interp));
        Image expected = test::raycaster().render(dense, camera, s);
        EXPECT_EQ(test::compareImages(sparse, expected).differing, 0u) << int(interp);
        EXPECT_GT(test::coverage(expected), 0.03);
    }
}

/// br_pageLookup at every brick of every level of `gpu`, against the host mirror.
void expectShaderReadsEveryLevel(const BrkFile& file, const GpuBrickedVolume& gpu) {
    std::vector<glm::uvec4> probes;
    std::vector<uint32_t> expected;
    for (int k = 0; k < file.levelCount(); ++k)
        for (size_t i = 0; i < file.layout(k).brickCount(); ++i) {
            glm::ivec3 p =
                file.layout(k).brickCoord(i) + glm::ivec3(0, 0, gpu.levels[size_t(k)].pageZ);
            probes.push_back(glm::uvec4(glm::uvec3(p), 0u));
            expected.push_back(gpu.pageTable->get(p));
        }
    gpu.pageTable->bind();
    test::runProbes("test_page_lookup.comp", probes.data(), probes.size(), sizeof probes[0]);
    size_t wrong = 0;
    for (size_t i = 0; i < probes.size(); ++i) wrong += probes[i].w != expected[i] ? 1 : 0;
    EXPECT_EQ(wrong, 0u) << file.path() << ": of " << probes.size() << " entries";
}

TEST_F(PageTableGpu, EveryLevelOfAFileReadsBackOnTheGpu) {
    BrkFile file(test::brickedFile("gen:vessels:96", 16, "vessels96_max", brk::LodFilter::Max));
    EXPECT_GT(file.levelCount(), 3);
    GpuBrickedVolume gpu = uploadAllLevels(file, {false, 0}, 1.0);
    expectShaderReadsEveryLevel(file, gpu);
}

/// Cubes of `edge`^3 voxels at `lo` and at `hi` (values rising along x + y + z from 1 to 2)
/// in a 1024^3 box, as a sparse .vdb bricked at B = 8: 128^3 bricks at level 0, almost all of
/// them Empty.
std::string blobsFile(const std::string& name, int lo, int hi, int edge) {
    std::string vdb = test::outputDir() + "/" + name + ".vdb";
    test::VdbGrid grid;
    grid.name = "density";
    for (glm::ivec3 corner : {glm::ivec3(lo), glm::ivec3(hi)})
        for (int z = 0; z < edge; ++z)
            for (int y = 0; y < edge; ++y)
                for (int x = 0; x < edge; ++x)
                    grid.on(corner + glm::ivec3(x, y, z),
                            1.0 + double(x + y + z) / double(3 * (edge - 1)));
    test::writeVdb(vdb, {grid});
    return test::brickedFile(vdb, 8, name);
}

/// Two small blobs (6^3) at opposite corners of the 1024^3 box.
std::string twoBlobsFile() {
    return blobsFile("page_table_two_blobs", 2, 1016, 6);
}

TEST_F(PageTableGpu, ALargeSparseBoxCostsItsDirectoryAndAFewBlocks) {
    BrkFile file(twoBlobsFile());
    ASSERT_GE(file.layout(0).gridDims().x, 125);
    // The flat stacked table: the largest grid in x and y, every level after another in z.
    size_t flatEntries = 0;
    glm::ivec3 g0 = file.layout(0).gridDims();
    for (int k = 0; k < file.levelCount(); ++k)
        flatEntries += size_t(g0.x) * size_t(g0.y) * size_t(file.layout(k).gridDims().z);
    GpuBrickedVolume gpu = uploadAllLevels(file, {false, 0}, 1.0);
    size_t sparse = gpu.pageTable->bytes();
    EXPECT_EQ(sparse + gpu.constants.bytes(), residencyTableBytes(file));
    std::printf("flat %zu B, directory + blocks %zu B (%zu blocks): %.0fx smaller\n",
                flatEntries * 4, sparse, gpu.pageTable->entries().blockCount(),
                double(flatEntries * 4) / double(sparse));
    EXPECT_LT(sparse * 100, flatEntries * 4);
    // Every level's entries read back as the file's kinds.
    size_t data = 0;
    for (int k = 0; k < file.levelCount(); ++k)
        for (size_t i = 0; i < file.layout(k).brickCount(); ++i) {
            uint32_t e = gpu.pageTable->get(file.layout(k).brickCoord(i) +
                                            glm::ivec3(0, 0, gpu.levels[size_t(k)].pageZ));
            bool isData = BrickKind(file.record(k, i).kind) == BrickKind::Data;
            data += isData ? 1 : 0;
            ASSERT_EQ(shared::br_entryKind(e),
                      isData ? shared::BR_PAGE_RESIDENT : shared::BR_PAGE_CONSTANT);
        }
    EXPECT_GE(data, 2u);
    expectShaderReadsEveryLevel(file, gpu);
}

TEST_F(PageTableGpu, OnlyDataBricksHaveIdsAndStamps) {
    // A missing entry carries the brick's id; ids number the Data bricks alone, level by level,
    // so that the request stamps (a uint per id) follow the stored bricks, not the 1024^3 box.
    BrkFile file(twoBlobsFile());
    GpuBrickedVolume gpu = uploadNoneResident(file, false, 1.0);
    size_t bricks = 0, data = 0;
    std::vector<int> seen;
    for (int k = 0; k < file.levelCount(); ++k)
        for (size_t i = 0; i < file.layout(k).brickCount(); ++i, ++bricks) {
            if (BrickKind(file.record(k, i).kind) != BrickKind::Data) continue;
            uint32_t e = gpu.pageTable->get(file.layout(k).brickCoord(i) +
                                            glm::ivec3(0, 0, gpu.levels[size_t(k)].pageZ));
            ASSERT_EQ(shared::br_entryKind(e), shared::BR_PAGE_MISSING);
            uint32_t id = shared::br_missingId(shared::br_entryPayload(e));
            EXPECT_EQ(id, data++) << "level " << k << " brick " << i;
            EXPECT_EQ(locateBrick(gpu.levels, id), std::make_pair(k, i));
        }
    EXPECT_GE(data, 2u);
    EXPECT_GT(bricks, 1000 * data);
    EXPECT_EQ(gpu.feedback->requestStamps.size(), data * sizeof(uint32_t));
}

/// Two blobs of 24^3 in the 1024^3 box: 2.4 M bricks over all levels, a few hundred Data.
std::string wideBlobsFile() {
    return blobsFile("page_table_wide_blobs", 40, 960, 24);
}

TEST_F(PageTableGpu, AWideSparseBoxStreamsUnderSixteenMiBAndDrawsWhatIsResident) {
    // Issue 12's smallest budget on a box of 2.4 M bricks: before the page directory, ids for
    // Data bricks only and maps coarser than a brick, its fixed part alone (a flat table of
    // 9.6 MB, stamps of 9.6 MB, maps at R = 8 of 25 MB) was refused. Now it opens, stays within
    // the budget, and its final image is the all-resident one, bit for bit, and not blank.
    BrkFile file(wideBlobsFile());
    RenderSettings s = test::rampSettings(Interpolation::Nearest, 128);
    s.regionSize = 8;
    Camera camera = Camera::orbit(file.desc(0), 30, 20, 1.2);
    ResidencyOptions o;
    o.gpuBudget = 16ull << 20;
    StreamingVolume v = openStreaming(file, std::make_shared<BrkFileReader>(file), s, o);
    EXPECT_GT(v.regionSize, file.layout(0).brickSize);
    s.regionSize = v.regionSize;
    StreamedFrame f = renderStreaming(*v.residency, test::raycaster(), v.maps.get(), camera, s, 20);
    EXPECT_TRUE(f.final) << "frames " << f.frames;
    EXPECT_LE(v.residency->totals().gpuPeakBytes, o.gpuBudget);
    EXPECT_GT(test::coverage(f.image), 0.0005) << "the blobs must show (17 of 16,384 pixels)";
    GpuBrickedVolume all = uploadAllLevels(file, {false, 0}, o.lodBias);
    Image expected = test::raycaster().render(all, v.maps.get(), camera, s);
    EXPECT_EQ(test::compareImages(f.image, expected).differing, 0u);
}

}  // namespace
}  // namespace brickray
