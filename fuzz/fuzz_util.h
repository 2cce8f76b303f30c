/// @file fuzz_util.h
/// What every libFuzzer harness shares: a scratch folder of its own where the input is written
/// under the name a reader expects (readers open files by path), the rule that an Error is the
/// normal answer to bad input (anything else escapes and libFuzzer reports it: a crash, a
/// sanitizer report, another exception type, a BR_CHECK abort), and a first-slab read that
/// never allocates more than a fixed cap whatever the header claims.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include <brickray/bricking/readers.h>
#include <brickray/bricking/volume_source.h>
#include <brickray/core/error.h>

namespace brickray::fuzz {

/// This process's scratch folder (created once under $TMPDIR, removed at exit).
const std::string& scratchDir();

/// Empties the scratch folder, so that no file of an earlier input is seen by this one.
void clearScratch();

/// Writes `bytes` to scratchDir()/name and returns the path.
std::string writeScratch(const std::string& name, std::string_view bytes);

/// The input as text.
inline std::string_view asText(const uint8_t* data, size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

/// Splits `input` at the first `marker`: (before, after); no marker: (input, "").
std::pair<std::string_view, std::string_view> splitAt(std::string_view input,
                                                      std::string_view marker);

/// The marker between a header and its detached data file in one fuzz input.
inline constexpr std::string_view kDataMarker = "\n@@DATA@@\n";

/// Prints `error` when $BRICKRAY_FUZZ_VERBOSE is set (to see why a seed is refused).
void reportError(const Error& error);

/// Runs `f`; an Error (IoError, InputError...) is the expected answer to bad input.
template <typename F>
void expectOnlyErrors(F&& f) {
    try {
        std::forward<F>(f)();
    } catch (const Error& error) {
        reportError(error);
    }
}

/// The most voxels readFirstSlab() reads into: a plane larger than this (a compressed input
/// may legitimately claim 1032 times its size) is not read, so that the harness itself never
/// allocates by what the input claims.
inline constexpr size_t kMaxPlaneVoxels = size_t(1) << 22;

/// Reads the first plane of `source` (readSlab, and readStoredSlab where the source has it),
/// unless it holds more than kMaxPlaneVoxels. Throws what the reader throws.
void readFirstSlab(VolumeSource& source);

/// Opens `path` with `options` (openVolumeSource) and reads its first plane: the path a header
/// parse and a first-slab read take. Bad input ends in an Error, which is swallowed.
void openAndReadFirstSlab(const std::string& path, const ReaderOptions& options = {});

}  // namespace brickray::fuzz
