// The JSON metadata block of a .brk file: writing it (deterministically: keys sorted, no
// timestamps, so that the same input gives the same bytes) and parsing it back with errors
// that name the file and the key.
#pragma once

#include <string>

#include <brickray/bricking/brk_file.h>

namespace brickray::brk {

/// The metadata as the JSON text stored in the file.
std::string metadataToJson(const BrkMetadata& metadata);
/// Parses the stored text; throws IoError(path, ...) naming a missing or bad key.
BrkMetadata metadataFromJson(const std::string& text, const std::string& path);

/// Histogram bins stored in the metadata.
inline constexpr int kHistogramBins = 256;

}  // namespace brickray::brk
