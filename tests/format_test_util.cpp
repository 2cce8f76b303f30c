#include "format_test_util.h"

#include <xxhash.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <brickray/core/error.h>

#include "test_util.h"

extern char** environ;

namespace brickray::test {

namespace fs = std::filesystem;

void DenseSource::readSlab(int z0, int count, float* values, uint8_t* active) {
    // A pass may start again at 0 once the last one is complete (bricking in bands of rows).
    if (z0 == 0 && nextZ_ == volume_.dims().z) nextZ_ = 0;
    EXPECT_EQ(z0, nextZ_) << "slabs must come in increasing z, each once per pass";
    nextZ_ = z0 + count;
    size_t plane = size_t(volume_.dims().x) * size_t(volume_.dims().y);
    const float* from = volume_.values().data() + size_t(z0) * plane;
    std::copy(from, from + size_t(count) * plane, values);
    if (sparse_ && active)
        for (size_t i = 0; i < size_t(count) * plane; ++i) active[i] = from[i] != 0.0f;
}

/// From wait4's rusage of the child.
long peakRssKiB(std::vector<std::string> args) {
    args.insert(args.begin(), BRICKRAY_EXE);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t quiet;  // the child's stdout (help text, summary) is not ours
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    EXPECT_EQ(posix_spawn(&pid, BRICKRAY_EXE, &quiet, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&quiet);
    int status = 0;
    struct rusage usage {};
    EXPECT_EQ(wait4(pid, &status, 0, &usage), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << args[1] << " failed";
    return usage.ru_maxrss;
}

DenseVolume makeVolume(glm::ivec3 dims, VoxelType type, uint32_t seed) {
    DenseVolume v(dims, type);
    std::mt19937 rng(seed);
    double lo = type == VoxelType::I16 ? -3000 : 0, hi = type == VoxelType::U8 ? 255 : 4000;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                double t = 0.5 + 0.5 * std::sin(0.3 * x + 0.2 * y) * std::cos(0.25 * z);
                double value = z < dims.z / 3 ? lo : lo + (hi - lo) * t + double(rng() % 7);
                float f = type == VoxelType::F32 ? float(value * 0.37)
                                                 : float(std::min(std::round(value), hi));
                if (type == VoxelType::F32 && rng() % 997 == 0) f = kNaN;
                v.at(x, y, z) = f;
            }
    v.desc().source = "test";
    return v;
}

std::string outPath(const std::string& name) {
    // One folder per test: ctest runs tests in parallel processes, and two writing the same
    // good.brk at once made each see the other's file appear.
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string dir = outputDir() + "/format/" + (info ? info->name() : "none");
    fs::create_directories(dir);
    std::string path = dir + "/" + name;
    fs::remove(path);
    return path;
}

std::string brickToFile(const DenseVolume& v, const std::string& name, BrickingOptions o,
                        bool sparse) {
    std::string path = outPath(name);
    o.syncToDisk = false;
    DenseSource source(v, sparse);
    brickVolumeToFile(source, path, o);
    return path;
}

bool sameBits(float a, float b) {
    return std::memcmp(&a, &b, sizeof(float)) == 0;
}

std::string readAll(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

void writeAll(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

void Format::makeGoodFile() {
    DenseVolume v = makeVolume({45, 37, 29}, VoxelType::U8, 11);
    BrickingOptions o;
    o.brickSize = 16, o.codec = brk::Codec::None;
    good_ = brickToFile(v, "good.brk", o);
    bytes_ = readAll(good_);
    bad_ = outPath("bad.brk");
    std::memcpy(&header_, bytes_.data(), sizeof(header_));
}

void Format::expectDetected(const std::string& what) {
    std::string reader = errorOf([&] {
        BrkFile file(bad_);
        for (int k = 0; k < file.levelCount(); ++k) file.readBrickedVolume(k);
    });
    EXPECT_NE(reader.find(what), std::string::npos) << "reader said: '" << reader << "'";
    EXPECT_NE(reader.find(bad_), std::string::npos) << reader;
    std::string verify = errorOf([&] { verifyBrkFile(bad_); });
    EXPECT_NE(verify.find(what), std::string::npos) << "verify said: '" << verify << "'";
}

void Format::resealIndex(std::string& bytes) {
    brk::FileHeader h;
    std::memcpy(&h, bytes.data(), sizeof(h));
    h.indexChecksum = XXH3_64bits(bytes.data() + h.indexOffset, h.indexSize);
    h.headerChecksum = XXH3_64bits(&h, offsetof(brk::FileHeader, headerChecksum));
    std::memcpy(bytes.data(), &h, sizeof(h));
}

brk::BrickRecord Format::recordOf(int level, size_t brick) {
    brk::LevelEntry e;
    std::memcpy(&e, bytes_.data() + header_.indexOffset + size_t(level) * sizeof(e), sizeof(e));
    brk::BrickRecord r;
    std::memcpy(&r, bytes_.data() + e.brickTableOffset + brick * sizeof(r), sizeof(r));
    return r;
}

}  // namespace brickray::test
