// What the .brk format suites share (test_format.cpp: round trips against brute force;
// test_format_faults.cpp: corruption, failures and memory): a dense VolumeSource, a test
// volume with every brick kind, bricking it into a per-test folder, and the Format fixture
// with a small good file to damage.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <brickray/bricking/brk_file.h>
#include <brickray/bricking/brk_writer.h>
#include <brickray/bricking/volume_source.h>
#include <brickray/core/volume.h>

namespace brickray::test {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A VolumeSource over a dense volume (optionally sparse: voxels equal to 0 are inactive),
/// read slab by slab like a file; fails the test unless slabs come in increasing z, each once
/// per pass over the volume.
class DenseSource final : public VolumeSource {
  public:
    explicit DenseSource(const DenseVolume& v, bool sparse = false) : volume_(v), sparse_(sparse) {}
    VolumeDesc desc() const override { return volume_.desc(); }
    bool sparse() const override { return sparse_; }
    void readSlab(int z0, int count, float* values, uint8_t* active) override;

  private:
    const DenseVolume& volume_;
    bool sparse_;
    int nextZ_ = 0;
};

/// Peak RSS in KiB of the brickray binary run with `args` (its stdout to /dev/null); fails the
/// test unless it exits 0.
long peakRssKiB(std::vector<std::string> args);

/// Whole numbers in the type's range with smooth parts, noise, constant slabs (so that every
/// brick kind occurs) and, for f32, fractions and a few NaN.
DenseVolume makeVolume(glm::ivec3 dims, VoxelType type, uint32_t seed = 1);

/// `name` in the running test's own folder under outputDir()/format, removed if it exists.
std::string outPath(const std::string& name);

/// Bricks `v` into outPath(name) (no fsync) and returns the path.
std::string brickToFile(const DenseVolume& v, const std::string& name, BrickingOptions o = {},
                        bool sparse = false);

bool sameBits(float a, float b);
std::string readAll(const std::string& path);
void writeAll(const std::string& path, const std::string& bytes);
/// The message of the IoError `f` throws ("" when it throws none).
std::string errorOf(const std::function<void()>& f);

/// Every test of the format suites; the corruption tests damage a copy of a small good file.
class Format : public ::testing::Test {
  protected:
    /// A small u8 file without compression (so that tests can edit payload bytes).
    void makeGoodFile();
    /// The reader fails at open or at the first brick read; verify fails too; both say `what`.
    void expectDetected(const std::string& what);
    /// Rewrites the brick table checksum chain so that only a semantic check can notice.
    void resealIndex(std::string& bytes);
    brk::BrickRecord recordOf(int level, size_t brick);

    std::string good_, bad_, bytes_;
    brk::FileHeader header_{};
};

}  // namespace brickray::test
