// What the bounds suites share (test_bounds.cpp: volume files; test_bounds_brk.cpp: .brk
// files): running a body in a child process under the memory and time limits, checking that
// it failed with one short printable line naming the file, and a folder per test.
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <string>

namespace brickray::test {

/// How much the child's address space may grow, and when it is killed.
constexpr uint64_t kMemoryBudgetBytes = uint64_t(256) << 20;
constexpr int kDeadlineSeconds = 10;

/// How a body run by runLimited() ended: its kind ('E' brickray::Error, 'N' no exception,
/// 'M' std::bad_alloc, 'X' another exception, 'C' a crash, 'T' killed at the deadline) and the
/// exception's message.
struct Outcome {
    char kind = 'C';
    std::string message;
};

/// The outcome in words, for a failure message.
std::string describe(const Outcome& o);

/// Runs `body` in a forked child whose address space may grow by kMemoryBudgetBytes (so any
/// larger allocation fails) and which is killed after kDeadlineSeconds.
Outcome runLimited(const std::function<void()>& body);

/// `body` fails, within the limits, with one short printable line that names `file` and holds
/// every one of `words`.
void expectCleanError(const std::function<void()>& body, const std::string& file,
                      std::initializer_list<std::string> words);

/// This test's own folder under outputDir(), emptied.
std::string folder();

/// Writes `bytes` to `path`, replacing what was there.
void writeBytes(const std::string& path, const std::string& bytes);

}  // namespace brickray::test
