/// @file error.h
/// Errors and invariants. Three kinds, as in OpenVDB and pbrt:
///  - bad input and I/O: typed exceptions that carry the file and what was expected;
///  - GPU/driver failures: GlError, with what was being attempted;
///  - broken invariants: BR_CHECK*, which print both operands and abort (programming errors).
/// Library code never terminates the process for bad input; tools/ catches Error at main.
#pragma once

#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace brickray {

/// How many characters of text from a file an error message quotes at most.
inline constexpr size_t kQuotedChars = 80;

/// Text from a file made safe to quote in a one-line error message: printable ASCII and
/// well-formed UTF-8 (a path such as "Knochen/Schädel µCT.nii") are kept; every other byte
/// becomes \xNN (control characters, C1 controls, bytes of broken or overlong sequences;
/// newline, carriage return and tab become \n, \r, \t). Text whose result is longer than
/// `maxChars` bytes is cut before the escape or character that would cross it and ends in
/// "...". A corrupted header then cannot spill raw binary over several lines of a terminal.
std::string printable(std::string_view text, size_t maxChars = kQuotedChars);

/// Base of every error the library reports for bad input, I/O or the GL environment.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A file could not be opened, read or written. The message names the file; it is one line
/// of printable text (the path and `what` pass through printable(), uncut), whatever bytes a
/// path named by a header or a library's message holds.
class IoError : public Error {
  public:
    IoError(const std::string& path, const std::string& what)
        : Error(printable(path, std::string_view::npos) + ": " +
                printable(what, std::string_view::npos)),
          path_(path) {}
    /// The file the error concerns.
    const std::string& path() const { return path_; }

  private:
    std::string path_;
};

/// Input that is well-formed as bytes but wrong in content (a bad option value, a bad preset).
class InputError : public Error {
  public:
    using Error::Error;
};

/// The OpenGL environment is missing something or a GL call failed.
class GlError : public Error {
  public:
    using Error::Error;
};

/// A shader failed to load or compile. The message is "file:line: message".
class ShaderError : public GlError {
  public:
    using GlError::GlError;
};

namespace detail {
[[noreturn]] void checkFailed(const char* file, int line, const std::string& message);

template <typename A, typename B>
[[noreturn]] void checkOpFailed(const char* file, int line, const char* expr, const A& a,
                                const B& b) {
    std::ostringstream os;
    os << "CHECK failed: " << expr << " with " << a << " vs " << b;
    checkFailed(file, line, os.str());
}
}  // namespace detail

}  // namespace brickray

/// Invariant check: aborts with the expression when false. Not for user input.
#define BR_CHECK(cond)                                                                            \
    do {                                                                                          \
        if (!(cond)) ::brickray::detail::checkFailed(__FILE__, __LINE__, "CHECK failed: " #cond); \
    } while (0)

#define BR_CHECK_OP(a, op, b)                                                               \
    do {                                                                                    \
        const auto& br_a_ = (a);                                                            \
        const auto& br_b_ = (b);                                                            \
        if (!(br_a_ op br_b_))                                                              \
            ::brickray::detail::checkOpFailed(__FILE__, __LINE__, #a " " #op " " #b, br_a_, \
                                              br_b_);                                       \
    } while (0)

#define BR_CHECK_EQ(a, b) BR_CHECK_OP(a, ==, b)
#define BR_CHECK_NE(a, b) BR_CHECK_OP(a, !=, b)
#define BR_CHECK_LT(a, b) BR_CHECK_OP(a, <, b)
#define BR_CHECK_LE(a, b) BR_CHECK_OP(a, <=, b)
#define BR_CHECK_GT(a, b) BR_CHECK_OP(a, >, b)
#define BR_CHECK_GE(a, b) BR_CHECK_OP(a, >=, b)
