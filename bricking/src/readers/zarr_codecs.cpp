/// @file zarr_codecs.cpp
/// Zarr chunk files and their compressors, each decoded into a buffer of exactly the chunk's
/// size: a stream that would write more, or ends short, is an IoError naming the chunk, so no
/// length a chunk file holds ever sizes an allocation. The formats are numcodecs' (which
/// python-zarr writes): blosc's own header (libblosc, which undoes shuffle and bitshuffle
/// itself), a zlib or a gzip stream, a zstd frame, and LZ4 as numcodecs frames it (the decoded
/// size as 4 little-endian bytes, then one LZ4 block). Without libblosc (BRICKRAY_HAVE_BLOSC)
/// a blosc chunk is an error that says so.
#include "zarr_codecs.h"

#include <array>
#include <cerrno>
#include <cstring>
#include <limits>

#include <fcntl.h>
#include <lz4.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>
#if BRICKRAY_HAVE_BLOSC
#include <blosc.h>
#endif

#include <brickray/core/error.h>

namespace brickray::readers::zarr {
namespace {

std::string sizeMismatch(size_t got, size_t expected) {
    return "decodes to " + std::to_string(got) + " bytes, not the chunk's " +
           std::to_string(expected);
}

/// zlib (windowBits 15) or gzip (31) into exactly `decoded` bytes, in one call: the caller keeps
/// chunks below 2 GiB, so both sizes fit zlib's counters.
void inflateChunk(const std::string& path, bool gzip, const uint8_t* data, size_t size,
                  uint8_t* out, size_t decoded) {
    z_stream stream{};
    if (inflateInit2(&stream, gzip ? 31 : 15) != Z_OK) throw IoError(path, "inflateInit failed");
    stream.next_in = const_cast<Bytef*>(data);
    stream.avail_in = uInt(size);
    stream.next_out = out;
    stream.avail_out = uInt(decoded);
    const int code = inflate(&stream, Z_FINISH);
    const size_t produced = decoded - stream.avail_out;
    const std::string message = stream.msg ? stream.msg : "";
    inflateEnd(&stream);
    const std::string kind = gzip ? "gzip" : "zlib";
    if (code == Z_STREAM_END && produced == decoded) return;
    if (code == Z_STREAM_END)
        throw IoError(path, kind + " chunk " + sizeMismatch(produced, decoded));
    if (code == Z_BUF_ERROR && stream.avail_out == 0)
        throw IoError(path, kind + " chunk decodes to more bytes than the chunk's " +
                                std::to_string(decoded));
    throw IoError(
        path, kind + " chunk is corrupt or truncated" + (message.empty() ? "" : ": " + message));
}

void zstdChunk(const std::string& path, const uint8_t* data, size_t size, uint8_t* out,
               size_t decoded) {
    const size_t got = ZSTD_decompress(out, decoded, data, size);
    if (ZSTD_isError(got))
        throw IoError(path, std::string("zstd chunk is corrupt: ") + ZSTD_getErrorName(got));
    if (got != decoded) throw IoError(path, "zstd chunk " + sizeMismatch(got, decoded));
}

void lz4Chunk(const std::string& path, const uint8_t* data, size_t size, uint8_t* out,
              size_t decoded) {
    if (size - 4 > size_t(std::numeric_limits<int>::max()) ||
        decoded > size_t(std::numeric_limits<int>::max()))
        throw IoError(path, "lz4 chunk larger than 2 GiB");
    const int got = LZ4_decompress_safe(reinterpret_cast<const char*>(data + 4),
                                        reinterpret_cast<char*>(out), int(size - 4), int(decoded));
    if (got < 0) throw IoError(path, "lz4 chunk is corrupt");
    if (size_t(got) != decoded)
        throw IoError(path, "lz4 chunk " + sizeMismatch(size_t(got), decoded));
}

/// Reads exactly `bytes` at `offset` of `fd`; throws IoError naming `path` otherwise.
void readExactly(const std::string& path, int fd, uint64_t offset, uint8_t* out, size_t bytes) {
    for (size_t done = 0; done < bytes;) {
        const ssize_t got = ::pread(fd, out + done, bytes - done, off_t(offset + done));
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0)
            throw IoError(path, got < 0 ? std::string("cannot read: ") + std::strerror(errno)
                                        : "file shrank while being read");
        done += size_t(got);
    }
}

/// `data`'s header is checked against its size first (requireDecodable: libblosc's own check).
void bloscChunk(const std::string& path, const uint8_t* data, uint8_t* out, size_t decoded) {
#if BRICKRAY_HAVE_BLOSC
    // The context form: no global state, safe from the bricker's read-ahead thread.
    const int got = blosc_decompress_ctx(data, out, decoded, 1);
    if (got <= 0 && decoded > 0) {
        // The header's codec: nullptr where its code names none that libblosc knows.
        const char* codec = blosc_cbuffer_complib(data);
        throw IoError(path, codec
                                ? std::string("blosc chunk is corrupt, or compressed with '") +
                                      codec + "', which this libblosc lacks"
                                : std::string("blosc chunk names an unknown codec in its header"));
    }
    if (size_t(got) != decoded)
        throw IoError(path, "blosc chunk " + sizeMismatch(size_t(got), decoded));
#else
    (void)data, (void)out, (void)decoded;
    throw IoError(path, "blosc chunks need a build with libblosc");
#endif
}

/// The most bytes `size` encoded bytes can decode to: the codec's largest ratio (deflate
/// codes at most 258 bytes in 2 bits; a zstd RLE block of 4 bytes gives 128 KiB; an LZ4
/// sequence gives under 255 bytes a byte; blosc's is its inner codec's, zstd's at most).
uint64_t maxDecodedBytes(Compressor compressor, size_t size) {
    const bool deflate = compressor == Compressor::Zlib || compressor == Compressor::Gzip;
    const bool zstd = compressor == Compressor::Zstd || compressor == Compressor::Blosc;
    const uint64_t ratio = deflate ? 1032 : compressor == Compressor::Lz4 ? 255 : zstd ? 32768 : 1;
    return uint64_t(size) * ratio;  // size is at most a chunk's bound (2^30 and a bit)
}

/// The size the chunk's own header declares, where its format has one (a zstd frame's content
/// size, numcodecs' LZ4 prefix, blosc's header), checked against `decoded`; and `decoded`
/// against what `size` bytes can hold. Throws IoError naming `path` otherwise, before the
/// chunk's buffer is allocated.
void requireDecodable(const std::string& path, Compressor compressor, const uint8_t* data,
                      size_t size, size_t decoded) {
    const std::string name = compressorName(compressor);
    if (compressor == Compressor::None && size != decoded)
        throw IoError(path, "uncompressed chunk of " + std::to_string(size) +
                                " bytes, not the chunk's " + std::to_string(decoded));
    if (compressor == Compressor::Zstd) {
        const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
        if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != ZSTD_CONTENTSIZE_ERROR &&
            declared != decoded)
            throw IoError(path, "zstd chunk declares " + std::to_string(declared) +
                                    " bytes, not the chunk's " + std::to_string(decoded));
    }
    if (compressor == Compressor::Lz4) {
        if (size < 4)
            throw IoError(path, "lz4 chunk of " + std::to_string(size) + " bytes: too short");
        uint32_t declared = 0;
        for (int i = 0; i < 4; ++i) declared |= uint32_t(data[i]) << (8 * i);
        if (declared != decoded)
            throw IoError(path, "lz4 chunk " + sizeMismatch(declared, decoded));
    }
#if BRICKRAY_HAVE_BLOSC
    if (compressor == Compressor::Blosc) {
        size_t declared = 0;
        if (blosc_cbuffer_validate(data, size, &declared) != 0)
            throw IoError(path, "blosc chunk is corrupt (bad header or sizes)");
        if (declared != decoded)
            throw IoError(path, "blosc chunk " + sizeMismatch(declared, decoded));
    }
#endif
    if (decoded > maxDecodedBytes(compressor, size))
        throw IoError(
            path, name + " chunk of " + std::to_string(size) + " bytes cannot hold the chunk's " +
                      std::to_string(decoded) + " bytes (" + name + " decodes to at most " +
                      std::to_string(maxDecodedBytes(compressor, 1)) + " times its size)");
}

}  // namespace

std::optional<Compressor> compressorNamed(const std::string& id) {
    const std::pair<const char*, Compressor> names[] = {{"blosc", Compressor::Blosc},
                                                        {"zlib", Compressor::Zlib},
                                                        {"gzip", Compressor::Gzip},
                                                        {"zstd", Compressor::Zstd},
                                                        {"lz4", Compressor::Lz4}};
    for (const auto& [name, compressor] : names)
        if (id == name) return compressor;
    return std::nullopt;
}

const char* compressorName(Compressor compressor) {
    switch (compressor) {
        case Compressor::None:
            return "none";
        case Compressor::Blosc:
            return "blosc";
        case Compressor::Zlib:
            return "zlib";
        case Compressor::Gzip:
            return "gzip";
        case Compressor::Zstd:
            return "zstd";
        case Compressor::Lz4:
            return "lz4";
    }
    return "?";
}

bool readChunkFile(const std::string& path, size_t maxBytes, std::vector<uint8_t>& bytes) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0 && (errno == ENOENT || errno == ENOTDIR)) return false;
    if (fd < 0) throw IoError(path, std::string("cannot open chunk: ") + std::strerror(errno));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat info {};
    if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode))
        throw IoError(path, "chunk is not a regular file");
    if (uint64_t(info.st_size) > maxBytes)
        throw IoError(path, "chunk file of " + std::to_string(info.st_size) +
                                " bytes: more than a chunk of this array can encode to (" +
                                std::to_string(maxBytes) + ")");
    bytes.resize(size_t(info.st_size));
    readExactly(path, fd, 0, bytes.data(), bytes.size());
    return true;
}

ShardReader::~ShardReader() {
    if (fd_ >= 0) ::close(fd_);
}

void ShardReader::open(const std::string& path, size_t chunks, bool indexAtEnd, bool crc32c) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1, path_ = path, index_.clear();
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0 && (errno == ENOENT || errno == ENOTDIR)) return;
    if (fd < 0) throw IoError(path, std::string("cannot open shard: ") + std::strerror(errno));
    fd_ = fd;
    struct stat info {};
    if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode))
        throw IoError(path, "shard is not a regular file");
    size_ = uint64_t(info.st_size);
    const uint64_t indexBytes = uint64_t(chunks) * 16 + (crc32c ? 4 : 0);
    if (size_ < indexBytes)
        throw IoError(path, "shard of " + std::to_string(size_) +
                                " bytes, shorter than its index of " + std::to_string(indexBytes));
    std::vector<uint8_t> raw(static_cast<size_t>(indexBytes));
    readExactly(path, fd, indexAtEnd ? size_ - indexBytes : 0, raw.data(), raw.size());
    if (crc32c) {
        uint32_t stored = 0;
        for (size_t i = 0; i < 4; ++i) stored |= uint32_t(raw[raw.size() - 4 + i]) << (8 * i);
        if (zarr::crc32c(raw.data(), raw.size() - 4) != stored)
            throw IoError(path, "shard index fails its crc32c checksum");
    }
    index_.resize(chunks * 2);
    for (size_t i = 0; i < index_.size(); ++i) {
        uint64_t value = 0;
        for (size_t b = 0; b < 8; ++b) value |= uint64_t(raw[i * 8 + b]) << (8 * b);
        index_[i] = value;
    }
}

bool ShardReader::read(const std::string& path, size_t chunks, bool indexAtEnd, bool crc32c,
                       size_t entry, size_t maxBytes, std::vector<uint8_t>& bytes) {
    if (path != path_ || (fd_ >= 0 && index_.size() != chunks * 2))
        open(path, chunks, indexAtEnd, crc32c);
    if (fd_ < 0) return false;
    const uint64_t offset = index_[entry * 2], size = index_[entry * 2 + 1];
    constexpr uint64_t kAbsent = ~uint64_t(0);
    if (offset == kAbsent && size == kAbsent) return false;
    if (offset > size_ || size > size_ - offset || size > maxBytes) {
        const std::string what = "shard index entry " + std::to_string(entry) + " (offset " +
                                 std::to_string(offset) + ", " + std::to_string(size) + " bytes)";
        path_.clear();  // read the index again next time rather than trust it
        throw IoError(path, what + (size > maxBytes ? " is more than a chunk can encode to"
                                                    : " points outside the file"));
    }
    bytes.resize(size_t(size));
    readExactly(path, fd_, offset, bytes.data(), bytes.size());
    return true;
}

void decodeChunk(const std::string& path, Compressor compressor, const uint8_t* data, size_t size,
                 std::vector<uint8_t>& chunk, size_t decoded) {
    requireDecodable(path, compressor, data, size, decoded);
    chunk.resize(decoded);
    uint8_t* out = chunk.data();
    switch (compressor) {
        case Compressor::None:
            if (size > 0) std::memcpy(out, data, size);
            return;
        case Compressor::Blosc:
            return bloscChunk(path, data, out, decoded);
        case Compressor::Zlib:
        case Compressor::Gzip:
            return inflateChunk(path, compressor == Compressor::Gzip, data, size, out, decoded);
        case Compressor::Zstd:
            return zstdChunk(path, data, size, out, decoded);
        case Compressor::Lz4:
            return lz4Chunk(path, data, size, out, decoded);
    }
}

uint32_t crc32c(const uint8_t* data, size_t size) {
    static const std::array<uint32_t, 256> table = [] {
        std::array<uint32_t, 256> t{};
        for (uint32_t i = 0; i < 256; ++i) {
            uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0x82F63B78u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
    return crc ^ 0xFFFFFFFFu;
}

}  // namespace brickray::readers::zarr
