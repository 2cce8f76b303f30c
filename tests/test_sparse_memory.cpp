// Bricking memory of sparse sources follows what is occupied, not the box: level sets of one
// dodecahedron at two widths 4x apart are bricked in forked children, each of which measures
// its peak RSS (VmHWM) with the grid loaded and again after bricking. The box's planes grow
// 16x from one to the other, the surface's cross-section in a plane (the dense tiles of a
// brick row) 4x. A binary of its own: the parent never starts TBB's threads, so the children
// fork from a process with one thread. BRICKRAY_TEST_SLAB_PATH=1 forces the slab path (the
// test must then fail).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/readers.h>

#include "test_util.h"
#include "vdb_test_grids.h"

namespace brickray {
namespace {

namespace fs = std::filesystem;

/// VmHWM of this process in KiB.
long peakRssKib() {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    return -1;
}

/// Runs `body` in a forked child that writes two numbers back; returns them.
template <typename Body>
std::pair<long, long> inChild(Body body) {
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
        std::pair<long, long> r{-1, -1};
        try {
            r = body();
        } catch (...) {
        }
        ssize_t n = ::write(fds[1], &r, sizeof(r));
        ::_exit(n == sizeof(r) ? 0 : 1);
    }
    ::close(fds[1]);
    std::pair<long, long> r{-1, -1};
    EXPECT_EQ(::read(fds[0], &r, sizeof(r)), ssize_t(sizeof(r)));
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    return r;
}

/// A narrow-band dodecahedron about `width` voxels across, written once.
std::string levelSet(int width) {
    std::string dir = test::outputDir() + "/sparse_memory";
    fs::create_directories(dir);
    std::string path = dir + "/dodeca_" + std::to_string(width) + ".vdb";
    if (fs::exists(path)) return path;
    inChild([&] {
        // Per process: parallel suites may write the same file; the rename is atomic.
        std::string tmp = path + ".tmp." + std::to_string(::getpid());
        test::writePlatonicLevelSet(tmp, "dodecahedron", 12, 0.5f * float(width),
                                    {0.3f, -1.1f, 0.7f}, 1.0f, 3.0f);
        fs::rename(tmp, path);
        return std::pair<long, long>{0, 0};
    });
    return path;
}

/// (peak RSS with the grid loaded, peak RSS after bricking) in KiB, in a child.
std::pair<long, long> brickInChild(const std::string& vdb, bool slabPath) {
    return inChild([&] {
        auto source = openVolumeSource(vdb);
        // Load every leaf (the reader loads them lazily) through one plane at a time.
        VolumeDesc desc = source->desc();
        {
            std::vector<float> plane(size_t(desc.dims.x) * size_t(desc.dims.y));
            std::vector<uint8_t> active(plane.size());
            for (int z = 0; z < desc.dims.z; ++z)
                source->readSlab(z, 1, plane.data(), active.data());
        }
        long loaded = peakRssKib();
        BrickingOptions o;
        o.brickSize = 16, o.overwrite = true, o.syncToDisk = false, o.slabPath = slabPath;
        brickVolumeToFile(*source, vdb + ".brk", o);
        return std::pair<long, long>{loaded, peakRssKib()};
    });
}

TEST(SparseBrickingMemory, GrowsFarLessThanTheBox) {
#ifdef BRICKRAY_SANITIZED
    GTEST_SKIP() << "sanitizer shadow memory and quarantine make RSS meaningless";
#endif
    const bool slab = std::getenv("BRICKRAY_TEST_SLAB_PATH") != nullptr;
    auto [smallLoaded, smallPeak] = brickInChild(levelSet(128), slab);
    auto [largeLoaded, largePeak] = brickInChild(levelSet(512), slab);
    ASSERT_GT(smallLoaded, 0);
    ASSERT_GT(largeLoaded, 0);
    // At least 1 MiB, so that a tiny working set does not make the ratio noise.
    double small = std::max(1024.0, double(smallPeak - smallLoaded));
    double large = std::max(1024.0, double(largePeak - largeLoaded));
    std::cout << "bricking RSS above the loaded grid: width 128 " << small / 1024
              << " MiB, width 512 " << large / 1024 << " MiB (" << large / small
              << "x; grid loaded " << smallLoaded / 1024 << ", " << largeLoaded / 1024 << " MiB)\n";
    // Bound: the width ratio. The tiled path's working set follows the dense tiles of a brick
    // row, the surface's cross-section (measured 2.7x to 3.0x with the grid loaded lazily,
    // 3.6x to 3.7x since the reader reads it whole: a lower "loaded"); the slab path's follows the
    // planes (measured 6.6x at these widths, 16x asymptotically). RSS does not depend on the
    // machine's load, and more cores add the same per-thread scratch at both widths.
    EXPECT_LT(large / small, 4.0);
}

TEST(SparseBrickingMemory, ATallBoxWithTwoVoxelsCostsWhatIsInIt) {
    // Two active voxels at opposite corners of a 512 x 512 x 8192 box (2.1e9 voxels, 8 GiB
    // dense): bricking must cost the bricks it writes, not the box. A region grid over the box
    // at R = 8 is 4.2 M regions, 32 MiB at 8 B each; the bricker once built one per level only
    // to read its dims (2 GB at 8192 wide). What stays is a brick row's tiles and slots, and
    // the index, which is written, not held.
#ifdef BRICKRAY_SANITIZED
    GTEST_SKIP() << "sanitizer shadow memory and quarantine make RSS meaningless";
#endif
    std::string dir = test::outputDir() + "/sparse_memory";
    fs::create_directories(dir);
    std::string vdb = dir + "/two_voxels_tall.vdb";
    test::VdbGrid grid;
    grid.name = "two";
    grid.on({0, 0, 0}, 1.0).on({511, 511, 8191}, 1.0);
    inChild([&] {
        test::writeVdb(vdb, {grid});
        return std::pair<long, long>{0, 0};
    });
    auto [loaded, peak] = brickInChild(vdb, false);
    ASSERT_GT(loaded, 0);
    double aboveMiB = double(peak - loaded) / 1024.0;
    std::cout << "bricking RSS above the loaded grid: " << aboveMiB << " MiB\n";
    EXPECT_LT(aboveMiB, 16.0);
}

}  // namespace
}  // namespace brickray
