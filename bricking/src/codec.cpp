#include "codec.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include <lz4.h>
#include <zstd.h>

namespace brickray::brk {
namespace {

struct ZstdContexts {
    ZSTD_CCtx* compress = ZSTD_createCCtx();
    ZSTD_DCtx* decompress = ZSTD_createDCtx();
    ~ZstdContexts() {
        ZSTD_freeCCtx(compress);
        ZSTD_freeDCtx(decompress);
    }
};

/// One context pair per thread: creating a zstd context per brick costs more than a small
/// brick's compression.
ZstdContexts& zstdContexts() {
    thread_local ZstdContexts contexts;
    return contexts;
}

size_t encodeZstd(int level, const uint8_t* data, size_t size, uint8_t* out) {
    size_t n = ZSTD_compressCCtx(zstdContexts().compress, out, ZSTD_compressBound(size), data, size,
                                 level);
    return ZSTD_isError(n) || n >= size ? 0 : n;
}

size_t encodeLz4(const uint8_t* data, size_t size, uint8_t* out) {
    int n = LZ4_compress_default(reinterpret_cast<const char*>(data), reinterpret_cast<char*>(out),
                                 int(size), LZ4_compressBound(int(size)));
    return n <= 0 || size_t(n) >= size ? 0 : size_t(n);
}

}  // namespace

size_t encodeBound(Codec codec, size_t size) {
    switch (codec) {
        case Codec::None:
            break;
        case Codec::Lz4:
            return std::max(size, size_t(LZ4_compressBound(int(size))));
        case Codec::Zstd:
            return std::max(size, ZSTD_compressBound(size));
    }
    return size;
}

size_t encodePayload(Codec codec, int level, const uint8_t* data, size_t size, uint8_t* out) {
    switch (codec) {
        case Codec::None:
            return 0;
        case Codec::Lz4:
            return encodeLz4(data, size, out);
        case Codec::Zstd:
            return encodeZstd(level, data, size, out);
    }
    return 0;
}

uint64_t maxDecodedSize(Codec codec, uint64_t storedSize) {
    constexpr uint64_t kLz4MaxRatio = 255, kZstdMaxRatio = 32768;
    const uint64_t ratio = codec == Codec::Lz4    ? kLz4MaxRatio
                           : codec == Codec::Zstd ? kZstdMaxRatio
                                                  : 1;
    return storedSize > UINT64_MAX / ratio ? UINT64_MAX : storedSize * ratio;
}

uint64_t claimedDecodedSize(Codec codec, const uint8_t* stored, size_t storedSize) {
    if (codec != Codec::Zstd) return kUnclaimedSize;
    // A payload is one frame with its content size (FORMAT.md); a frame that does not say,
    // or no frame at all, claims nothing and fails to decode to the brick's size instead.
    unsigned long long size = ZSTD_getFrameContentSize(stored, storedSize);
    return size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN ? kUnclaimedSize
                                                                              : uint64_t(size);
}

bool decodePayload(Codec codec, const uint8_t* stored, size_t storedSize, uint8_t* out,
                   size_t decodedSize) {
    switch (codec) {
        case Codec::None:
            if (storedSize != decodedSize) return false;
            std::memcpy(out, stored, decodedSize);
            return true;
        case Codec::Lz4: {
            int n = LZ4_decompress_safe(reinterpret_cast<const char*>(stored),
                                        reinterpret_cast<char*>(out), int(storedSize),
                                        int(decodedSize));
            return n >= 0 && size_t(n) == decodedSize;
        }
        case Codec::Zstd: {
            size_t n = ZSTD_decompressDCtx(zstdContexts().decompress, out, decodedSize, stored,
                                           storedSize);
            return !ZSTD_isError(n) && n == decodedSize;
        }
    }
    return false;
}

}  // namespace brickray::brk
