/// @file zarr_codecs.h
/// Reading one Zarr chunk file and decoding its bytes (private to the Zarr reader): the
/// compressors of Zarr v2 and the bytes-to-bytes codecs of v3.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace brickray::readers::zarr {

/// A chunk's compression: numcodecs' ids (v2 "compressor", v3 bytes-to-bytes codecs).
enum class Compressor : uint8_t { None, Blosc, Zlib, Gzip, Zstd, Lz4 };

/// The compressor a numcodecs id or v3 codec name names, nullopt where brickray has none.
std::optional<Compressor> compressorNamed(const std::string& id);
/// Its name, for messages.
const char* compressorName(Compressor compressor);

/// The bytes of the chunk file `path` into `bytes`; false (nothing read) where it does not
/// exist, which Zarr reads as a chunk of the fill value. Throws IoError naming the file where
/// it is not a regular file, cannot be read, or holds more than `maxBytes`.
bool readChunkFile(const std::string& path, size_t maxBytes, std::vector<uint8_t>& bytes);

/// Decodes `size` encoded bytes into exactly `decoded` bytes at `out`. Throws IoError naming
/// `path` where the data is corrupt or decodes to another size.
void decodeChunk(const std::string& path, Compressor compressor, const uint8_t* data, size_t size,
                 uint8_t* out, size_t decoded);

/// CRC-32C (Castagnoli) of `size` bytes: the v3 crc32c codec's checksum.
uint32_t crc32c(const uint8_t* data, size_t size);

}  // namespace brickray::readers::zarr
