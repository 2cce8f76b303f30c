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

/// The shard files of a sharded v3 array, read one chunk at a time: the index of the shard
/// last asked for is kept (a slab's chunks lie in few shards), its file open.
class ShardReader {
  public:
    ShardReader() = default;
    ShardReader(const ShardReader&) = delete;
    ShardReader& operator=(const ShardReader&) = delete;
    ~ShardReader();
    /// The encoded bytes of chunk `entry` (in C order of the shard's chunks, of which it holds
    /// `chunks`) of the shard file `path` into `bytes`; false where the shard or the chunk is
    /// absent (the fill value). The index (16 bytes a chunk, then 4 of CRC-32C where
    /// `crc32c`) lies at the file's end or start. Throws IoError naming the file where the index
    /// is short, fails its checksum, or points outside the file or at more than `maxBytes`.
    bool read(const std::string& path, size_t chunks, bool indexAtEnd, bool crc32c, size_t entry,
              size_t maxBytes, std::vector<uint8_t>& bytes);

  private:
    void open(const std::string& path, size_t chunks, bool indexAtEnd, bool crc32c);

    std::string path_;
    int fd_ = -1;  ///< -1: no file (a missing shard, or none opened)
    uint64_t size_ = 0;
    std::vector<uint64_t> index_;  ///< offset and size of each chunk
};

/// Decodes `size` encoded bytes into exactly `decoded` bytes, `chunk` resized to them. Throws
/// IoError naming `path` where the data is corrupt or decodes to another size, and before
/// `chunk` is resized where its header declares another size or `size` bytes of the codec
/// cannot hold `decoded` (its largest ratio: a chunk file never sizes a buffer beyond it).
void decodeChunk(const std::string& path, Compressor compressor, const uint8_t* data, size_t size,
                 std::vector<uint8_t>& chunk, size_t decoded);

/// CRC-32C (Castagnoli) of `size` bytes: the v3 crc32c codec's checksum.
uint32_t crc32c(const uint8_t* data, size_t size);

}  // namespace brickray::readers::zarr
