/// @file error.h
/// Errors and invariants. Three kinds, as in OpenVDB and pbrt:
///  - bad input and I/O: typed exceptions that carry the file and what was expected;
///  - GPU/driver failures: GlError, with what was being attempted;
///  - broken invariants: BR_CHECK*, which print both operands and abort (programming errors).
/// Library code never terminates the process for bad input; tools/ catches Error at main.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace brickray {

/// Base of every error the library reports for bad input, I/O or the GL environment.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A file could not be opened, read or written. The message names the file.
class IoError : public Error {
  public:
    IoError(const std::string& path, const std::string& what)
        : Error(path + ": " + what), path_(path) {}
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
