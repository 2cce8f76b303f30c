#include "soak_reader.h"

#include <chrono>
#include <string>
#include <thread>

#include <brickray/core/error.h>

namespace brickray::test {

FaultInjectingReader::FaultInjectingReader(const BrkFile& file, uint32_t seed)
    : real_(file), file_(file), rng_(seed) {
    for (int k = 0; k < file.levelCount(); ++k) {
        dataBricks_.emplace_back();
        for (size_t i = 0; i < file.layout(k).brickCount(); ++i)
            if (BrickKind(file.record(k, i).kind) == BrickKind::Data)
                dataBricks_.back().push_back(i);
    }
}

void FaultInjectingReader::setRates(double errorRate, double shortRate) {
    errorRate_ = errorRate;
    shortRate_ = shortRate;
}

std::set<BrickKey> FaultInjectingReader::failed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return failed_;
}

uint64_t FaultInjectingReader::readsAfterFailure() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return readsAfterFailure_;
}

size_t FaultInjectingReader::swapped(int level, size_t index) const {
    const std::vector<size_t>& data = dataBricks_[size_t(level)];
    for (size_t k = 0; k < data.size(); ++k)
        if (data[k] == index) return data[(k + 1) % data.size()];
    return index;
}

Brick FaultInjectingReader::read(int level, size_t index) const {
    BrickKey key(level, index);
    double draw;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        readsAfterFailure_ += failed_.count(key);
        draw = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
    }
    if (int ms = stallMs_.exchange(0); ms > 0) {
        ++stalling_;
        std::this_thread::sleep_for(std::chrono::milliseconds(ms));
        --stalling_;
        ++stalls_;
    }
    try {
        return readWithFaults(level, index, draw);
    } catch (const Error&) {
        std::lock_guard<std::mutex> lock(mutex_);
        failed_.insert(key);
        throw;
    }
}

Brick FaultInjectingReader::readWithFaults(int level, size_t index, double draw) const {
    // The messages are the ones BrkFile::readAt raises for EIO and for a pread that returns 0
    // before the payload's end: the manager cannot tell them from real ones.
    const brk::BrickRecord& r = file_.record(level, index);
    std::string name = "level " + std::to_string(level) + " brick " + std::to_string(index);
    if (draw < errorRate_) {
        ++injectedErrors_;
        throw IoError(file_.path(), "cannot read " + name + " at offset " +
                                        std::to_string(r.payloadOffset) +
                                        ": Input/output error (injected)");
    }
    if (draw < errorRate_ + shortRate_) {
        ++injectedShort_;
        throw IoError(file_.path(),
                      "truncated at offset " + std::to_string(r.payloadOffset + r.storedSize / 2) +
                          " (expected " + std::to_string(r.payloadOffset + r.storedSize) +
                          " bytes for " + name + ", injected short read)");
    }
    try {
        return real_.read(level, swap_ ? swapped(level, index) : index);
    } catch (const Error&) {
        ++realErrors_;
        throw;
    }
}

}  // namespace brickray::test
