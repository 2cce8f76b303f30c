// Payload codecs of the .brk format. A brick is compressed on its own (no dictionary, no
// shared state between bricks) so that any brick can be decoded alone, in any order, on any
// thread. The frame formats are the libraries' own: LZ4 block format (no frame header; the
// decoded size is known from the layout), zstd frame format (ZSTD_compress).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <brickray/bricking/brk_format.h>

namespace brickray::brk {

/// Bytes encodePayload() may write for `size` bytes of input (at least `size`).
size_t encodeBound(Codec codec, size_t size);

/// Encodes `size` bytes into `out` (room for encodeBound(codec, size) bytes) and returns the
/// encoded size, or 0 when the codec would not make the payload smaller: the caller then
/// stores the raw bytes with Codec::None.
size_t encodePayload(Codec codec, int level, const uint8_t* data, size_t size, uint8_t* out);

/// The most bytes `storedSize` bytes of `codec` can decode to, from the codec's format: LZ4
/// writes a match of 255 more bytes per extra length byte (at most 255:1), a zstd block of up
/// to 128 KiB can be a 4-byte RLE block (at most 32768:1). A payload whose brick needs more is
/// corrupt, and is refused before a buffer is sized by the brick.
uint64_t maxDecodedSize(Codec codec, uint64_t storedSize);

/// The decoded size a payload's own header claims (the zstd frame content size), or
/// kUnclaimedSize when the codec stores none (None, LZ4) or the frame does not say.
uint64_t claimedDecodedSize(Codec codec, const uint8_t* stored, size_t storedSize);
inline constexpr uint64_t kUnclaimedSize = UINT64_MAX;

/// Decodes `stored` into exactly `decodedSize` bytes of `out`; false when the data is corrupt
/// or does not decode to that size.
bool decodePayload(Codec codec, const uint8_t* stored, size_t storedSize, uint8_t* out,
                   size_t decodedSize);

}  // namespace brickray::brk
