// A progress bar on stderr for long work: bytes done of total, throughput and time left,
// redrawn at most 10 times a second, and silent when stderr is not a terminal (logs and pipes
// stay clean) or when the user asked for --quiet.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace brickray::tools {

class ProgressBar {
  public:
    /// `label` starts the line ("bricking"); the bar is drawn only if `enabled` and stderr is a
    /// terminal.
    ProgressBar(std::string label, bool enabled);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    /// Reports progress; draws when 100 ms have passed since the last draw (or at the end).
    void update(uint64_t done, uint64_t total);
    /// Clears the line, so that what follows starts at column 0.
    void finish();
    bool active() const { return active_; }

  private:
    void draw(uint64_t done, uint64_t total, std::chrono::steady_clock::time_point now);

    std::string label_;
    bool active_;
    bool drawn_ = false;
    std::mutex mutex_;
    std::chrono::steady_clock::time_point start_, lastDraw_;
};

/// "1.5 GiB", "230 MiB", "12 KiB", "17 B".
std::string formatBytes(uint64_t bytes);

}  // namespace brickray::tools
