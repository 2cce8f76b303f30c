#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace brickray::tools {

std::string formatBytes(uint64_t bytes) {
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    double value = double(bytes);
    int unit = 0;
    while (value >= 1024.0 && unit < 4) value /= 1024.0, ++unit;
    char text[32];
    std::snprintf(text, sizeof(text), unit == 0 ? "%.0f %s" : "%.1f %s", value, units[unit]);
    return text;
}

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)),
      active_(enabled && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_) {}

ProgressBar::~ProgressBar() {
    finish();
}

void ProgressBar::update(uint64_t done, uint64_t total) {
    if (!active_) return;
    std::lock_guard lock(mutex_);
    auto now = std::chrono::steady_clock::now();
    if (done < total && now - lastDraw_ < std::chrono::milliseconds(100)) return;
    lastDraw_ = now;
    draw(done, total, now);
}

void ProgressBar::draw(uint64_t done, uint64_t total, std::chrono::steady_clock::time_point now) {
    double seconds = std::chrono::duration<double>(now - start_).count();
    double fraction = total > 0 ? double(done) / double(total) : 1.0;
    double rate = seconds > 0 ? double(done) / seconds : 0.0;  // bytes per second
    int eta = rate > 0 ? int(double(total - done) / rate) : 0;
    constexpr int kWidth = 30;
    std::string bar(size_t(fraction * kWidth), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%s [%s] %3d%% %s / %s  %.0f MB/s  ETA %d:%02d  ", label_.c_str(),
                 bar.c_str(), int(fraction * 100.0), formatBytes(done).c_str(),
                 formatBytes(total).c_str(), rate / 1e6, eta / 60, eta % 60);
    std::fflush(stderr);
    drawn_ = true;
}

void ProgressBar::finish() {
    if (!active_ || !drawn_) return;
    std::fprintf(stderr, "\r\033[K");  // erase the bar's line
    std::fflush(stderr);
    drawn_ = false;
}

}  // namespace brickray::tools
