// brick_loader.h (residency-internal): reads bricks on worker threads for the residency
// manager. Ids go in, decoded bricks (or the error that stopped them) come out; the manager
// takes the results on its own thread, so that only it touches GL.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <brickray/bricking/bricker.h>

namespace brickray::detail {

/// A finished read.
struct LoadResult {
    uint32_t id = 0;
    Brick brick;
    std::string error;  ///< empty on success
};

/// A pool of threads that call `read(id)` for every id pushed, in order of pushing.
class BrickLoader {
  public:
    /// `read` returns the brick of a global id or throws; it is called from `threads` threads.
    BrickLoader(std::function<Brick(uint32_t)> read, int threads);
    ~BrickLoader();
    BrickLoader(const BrickLoader&) = delete;
    BrickLoader& operator=(const BrickLoader&) = delete;

    void push(uint32_t id);
    /// Everything finished so far; with `wait`, first waits until nothing is pending.
    std::vector<LoadResult> take(bool wait);
    /// Reads queued or in flight.
    size_t pending();

  private:
    void work();

    std::function<Brick(uint32_t)> read_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    std::deque<uint32_t> queue_;
    std::vector<LoadResult> results_;
    size_t pending_ = 0;
    bool stop_ = false;
    std::vector<std::thread> workers_;
};

}  // namespace brickray::detail
