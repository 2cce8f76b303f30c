#include "brick_loader.h"

#include <algorithm>
#include <exception>
#include <iterator>
#include <utility>

namespace brickray::detail {

BrickLoader::BrickLoader(std::function<Brick(uint32_t)> read, int threads)
    : read_(std::move(read)) {
    for (int t = 0; t < std::max(threads, 1); ++t) workers_.emplace_back([this] { work(); });
}

BrickLoader::~BrickLoader() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
}

void BrickLoader::push(uint32_t id) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(id);
        ++pending_;
    }
    wake_.notify_one();
}

std::vector<LoadResult> BrickLoader::take(bool wait) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (wait) done_.wait(lock, [this] { return pending_ == 0; });
    std::vector<LoadResult> out(std::make_move_iterator(results_.begin()),
                                std::make_move_iterator(results_.end()));
    results_.clear();
    return out;
}

size_t BrickLoader::pending() {
    std::lock_guard<std::mutex> lock(mutex_);
    return pending_;
}

void BrickLoader::work() {
    for (;;) {
        uint32_t id;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
            if (stop_) return;
            id = queue_.front();
            queue_.pop_front();
        }
        LoadResult r{id, {}, {}};
        try {
            r.brick = read_(id);
            if (r.brick.kind != BrickKind::Data) r.error = "the reader returned no payload";
        } catch (const std::exception& e) {
            r.error = e.what();
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            results_.push_back(std::move(r));
            --pending_;
        }
        done_.notify_all();
    }
}

}  // namespace brickray::detail
