#include "bounds_test_util.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <brickray/core/error.h>

#include "test_util.h"

namespace brickray::test {
namespace {

namespace fs = std::filesystem;

/// The process's address-space size from /proc/self/status, in bytes (unused under ASan).
[[maybe_unused]] uint64_t addressSpaceBytes() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.starts_with("VmSize:")) return std::stoull(line.substr(7)) * 1024;
    return 0;
}

}  // namespace

std::string describe(const Outcome& o) {
    const std::string kinds = "ENMXCT";
    const char* names[] = {"brickray::Error",      "no error", "std::bad_alloc",
                           "some other exception", "a crash",  "no end within 10 s"};
    return names[kinds.find(o.kind)] + (o.message.empty() ? "" : ": " + o.message);
}

Outcome runLimited(const std::function<void()>& body) {
    int fds[2];
    if (::pipe(fds) != 0) return {'C', "pipe failed"};
    pid_t pid = ::fork();
    if (pid == 0) {
        ::close(fds[0]);
#if !defined(__SANITIZE_ADDRESS__)  // ASan reserves terabytes of shadow memory
        const rlimit limit{addressSpaceBytes() + kMemoryBudgetBytes, RLIM_INFINITY};
        ::setrlimit(RLIMIT_AS, &limit);
#endif
        std::string report = "N";
        try {
            body();
        } catch (const Error& e) {
            report = std::string("E") + e.what();
        } catch (const std::bad_alloc&) {
            report = "M";
        } catch (const std::exception& e) {
            report = std::string("X") + e.what();
        }
        _exit(::write(fds[1], report.data(), report.size()) < 0 ? 2 : 0);
    }
    ::close(fds[1]);
    std::string report;
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kDeadlineSeconds);
    for (char buffer[4096];;) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        pollfd p{fds[0], POLLIN, 0};
        if (left.count() <= 0 || ::poll(&p, 1, int(left.count())) == 0) {
            ::kill(pid, SIGKILL);
            report = "T";
            break;
        }
        ssize_t n = ::read(fds[0], buffer, sizeof(buffer));
        if (n <= 0) break;
        report.append(buffer, size_t(n));
    }
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (report.empty() || (report != "T" && !WIFEXITED(status))) return {'C', ""};
    return {report[0], report.substr(1)};
}

void expectCleanError(const std::function<void()>& body, const std::string& file,
                      std::initializer_list<std::string> words) {
    SCOPED_TRACE(file);
    Outcome o = runLimited(body);
    ASSERT_EQ(o.kind, 'E') << describe(o);
    const std::string& m = o.message;  // nothing printable() would escape, so no newline either
    EXPECT_EQ(printable(m, std::string::npos), m);
    EXPECT_LT(o.message.size(), 1000u) << "quoted text is not capped: " << o.message;
    EXPECT_NE(o.message.find(printable(file, std::string::npos)), std::string::npos) << o.message;
    for (const std::string& word : words)
        EXPECT_NE(o.message.find(word), std::string::npos)
            << "no '" << word << "' in " << o.message;
}

std::string folder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    fs::path dir = fs::path(outputDir()) / "bounds" / info->name();
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

}  // namespace brickray::test
