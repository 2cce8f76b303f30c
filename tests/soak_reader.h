// The soak's fault-injecting BrickReader (test_soak.cpp): the real reader of a scratch copy of
// a .brk, with read errors and short reads at random rates, a stall of a second or more when
// armed, and a wrong-brick mode that the soak's image oracle must catch. It keeps the books the
// soak checks: which bricks failed, and whether a failed brick was ever read again.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <brickray/residency/brick_reader.h>

namespace brickray::test {

/// A brick's (level, index in the level).
using BrickKey = std::pair<int, size_t>;

class FaultInjectingReader : public BrickReader {
  public:
    /// Reads `file` (the scratch copy the soak truncates and replaces); draws faults from `seed`.
    FaultInjectingReader(const BrkFile& file, uint32_t seed);

    /// Brick (level, index): may sleep, may throw the IoError a failed or short read raises.
    Brick read(int level, size_t index) const override;

    /// Probability per read of an injected EIO and of an injected short read.
    void setRates(double errorRate, double shortRate);
    /// The next read sleeps `ms` milliseconds first (a reader stuck on a slow disk).
    void armStall(int ms) { stallMs_ = ms; }
    /// Reads asleep in a stall right now.
    int stalling() const { return stalling_; }
    /// Every read returns the payload of the next Data brick of its level: the wrong brick.
    void swapPayloads(bool on) { swap_ = on; }

    /// Bricks whose read threw (injected, or the real reader's error).
    std::set<BrickKey> failed() const;
    /// Reads of a brick after one of its reads had thrown (a bad brick is never read again).
    uint64_t readsAfterFailure() const;
    uint64_t injectedErrors() const { return injectedErrors_; }
    uint64_t injectedShortReads() const { return injectedShort_; }
    uint64_t stalls() const { return stalls_; }
    uint64_t realErrors() const { return realErrors_; }

  private:
    Brick readWithFaults(int level, size_t index, double draw) const;
    size_t swapped(int level, size_t index) const;

    BrkFileReader real_;
    const BrkFile& file_;
    std::vector<std::vector<size_t>> dataBricks_;  ///< by level: indices of Data bricks
    std::atomic<double> errorRate_{0.0}, shortRate_{0.0};
    mutable std::atomic<int> stallMs_{0};
    std::atomic<bool> swap_{false};
    mutable std::atomic<int> stalling_{0};
    mutable std::atomic<uint64_t> injectedErrors_{0}, injectedShort_{0}, stalls_{0}, realErrors_{0};
    mutable std::mutex mutex_;  ///< guards the generator and the books below
    mutable std::mt19937 rng_;
    mutable std::set<BrickKey> failed_;
    mutable uint64_t readsAfterFailure_ = 0;
};

}  // namespace brickray::test
