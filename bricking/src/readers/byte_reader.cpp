/// @file byte_reader.cpp
/// Plain, gzip and zlib byte streams for the dense readers.
///
/// Compressed streams keep their decoder state and position between reads, so reading slabs in
/// increasing z decompresses the file exactly once; a read before the current position
/// restarts the decoder (the VolumeSource contract allows other orders to be slower). A stream
/// that ends before the bytes a header promised is an IoError ("truncated"), never zero-filled
/// data.
#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <brickray/core/error.h>

#include "reader_util.h"

namespace brickray::readers {
namespace {

constexpr size_t kChunkBytes = size_t(1) << 16;

std::string errnoText() {
    return std::strerror(errno);
}

/// `offset` counts decompressed bytes for compressed streams.
std::string truncatedMessage(uint64_t offset, size_t wanted, uint64_t got) {
    return "truncated: unexpected end of data at byte " + std::to_string(offset + got) +
           " (needed " + std::to_string(offset + wanted) + ")";
}

/// A file descriptor closed on destruction.
class FileHandle {
  public:
    explicit FileHandle(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY)) {
        if (fd_ < 0) throw IoError(path, "cannot open: " + errnoText());
    }
    ~FileHandle() {
        if (fd_ >= 0) ::close(fd_);
    }
    FileHandle(const FileHandle&) = delete;
    FileHandle& operator=(const FileHandle&) = delete;
    int fd() const { return fd_; }
    /// Gives up ownership (to gzdopen, which closes it).
    int release() { return std::exchange(fd_, -1); }

  private:
    int fd_;
};

class PlainReader final : public ByteReader {
  public:
    PlainReader(const std::string& path, uint64_t start) : path_(path), file_(path), start_(start) {
        // Slabs are read in increasing z: a larger read-ahead window (a hint only).
        ::posix_fadvise(file_.fd(), 0, 0, POSIX_FADV_SEQUENTIAL);
    }

    void read(uint64_t offset, void* destination, size_t bytes) override {
        auto* out = static_cast<uint8_t*>(destination);
        size_t done = 0;
        while (done < bytes) {
            ssize_t got =
                ::pread(file_.fd(), out + done, bytes - done, off_t(start_ + offset + done));
            if (got < 0 && errno == EINTR) continue;
            if (got < 0) throw IoError(path_, "read failed: " + errnoText());
            if (got == 0) throw IoError(path_, truncatedMessage(offset, bytes, done));
            done += size_t(got);
        }
    }

  private:
    std::string path_;
    FileHandle file_;
    uint64_t start_;
};

/// Skips forward in a decompressed stream by reading into a scratch buffer, so that running
/// out of data is detected like in any other read.
template <typename ReadFn>
void skipBytes(uint64_t count, ReadFn&& readChunk) {
    std::array<uint8_t, kChunkBytes> scratch;
    while (count > 0) {
        size_t n = size_t(std::min<uint64_t>(count, scratch.size()));
        readChunk(scratch.data(), n);
        count -= n;
    }
}

class GzipReader final : public ByteReader {
  public:
    GzipReader(const std::string& path, uint64_t start) : path_(path) {
        FileHandle file(path);
        // gzdopen starts at the descriptor's current position (and gzrewind returns there):
        // this is how an attached NRRD header is skipped in the compressed file.
        if (::lseek(file.fd(), off_t(start), SEEK_SET) < 0)
            throw IoError(path, "cannot seek to byte " + std::to_string(start));
        gz_ = gzdopen(file.fd(), "rb");
        if (!gz_) throw IoError(path, "cannot open gzip stream");
        file.release();
        gzbuffer(gz_, unsigned(kChunkBytes));
    }
    ~GzipReader() override { gzclose(gz_); }
    GzipReader(const GzipReader&) = delete;
    GzipReader& operator=(const GzipReader&) = delete;

    void read(uint64_t offset, void* destination, size_t bytes) override {
        if (offset < position_) {
            if (gzrewind(gz_) != 0) throw IoError(path_, "cannot rewind gzip stream");
            position_ = 0;
        }
        skipBytes(offset - position_, [&](void* d, size_t n) { readExactly(d, n); });
        readExactly(destination, bytes);
    }

  private:
    void readExactly(void* destination, size_t bytes) {
        auto* out = static_cast<uint8_t*>(destination);
        size_t done = 0;
        while (done < bytes) {
            unsigned n = unsigned(std::min<size_t>(bytes - done, kChunkBytes));
            int got = gzread(gz_, out + done, n);
            if (got <= 0) throwReadError(got, bytes - done);
            done += size_t(got);
            position_ += uint64_t(got);
        }
    }

    /// zlib reports a stream that stops early as Z_BUF_ERROR ("unexpected end of file"),
    /// possibly only on the read after the last bytes it could decode.
    [[noreturn]] void throwReadError(int got, size_t missing) const {
        int code = Z_OK;
        std::string detail = gzerror(gz_, &code);
        // zlib prefixes its message with the stream's name, "<fd:N>" after gzdopen.
        detail = detail.substr(detail.find(": ") == std::string::npos ? 0 : detail.find(": ") + 2);
        detail = code == Z_OK || detail.empty() ? "" : " (" + detail + ")";
        if (got == 0 || code == Z_BUF_ERROR)
            throw IoError(path_, truncatedMessage(position_, missing, 0) + detail);
        throw IoError(path_, "corrupt gzip data" + detail);
    }

    std::string path_;
    gzFile gz_ = nullptr;
    uint64_t position_ = 0;  ///< decompressed bytes consumed so far
};

class InflateReader final : public ByteReader {
  public:
    InflateReader(const std::string& path, uint64_t start)
        : path_(path), file_(path), start_(start), input_(kChunkBytes) {
        restart();
    }
    ~InflateReader() override { inflateEnd(&stream_); }
    InflateReader(const InflateReader&) = delete;
    InflateReader& operator=(const InflateReader&) = delete;

    void read(uint64_t offset, void* destination, size_t bytes) override {
        if (offset < position_) restart();
        skipBytes(offset - position_, [&](void* d, size_t n) { readExactly(d, n); });
        // z_stream counts in 32 bits: very large planes go in pieces.
        auto* out = static_cast<uint8_t*>(destination);
        for (size_t done = 0; done < bytes;) {
            size_t n = std::min<size_t>(bytes - done, size_t(1) << 30);
            readExactly(out + done, n);
            done += n;
        }
    }

  private:
    void restart() {
        if (initialised_) inflateEnd(&stream_);
        stream_ = {};
        // 15 + 32: a zlib or a gzip header, detected automatically.
        if (inflateInit2(&stream_, 15 + 32) != Z_OK) throw IoError(path_, "inflateInit failed");
        initialised_ = true;
        filePosition_ = start_;
        position_ = 0;
        finished_ = false;
    }

    /// Refills the input buffer from the file; false at end of file.
    bool refill() {
        ssize_t got = ::pread(file_.fd(), input_.data(), input_.size(), off_t(filePosition_));
        if (got < 0) throw IoError(path_, "read failed: " + errnoText());
        filePosition_ += uint64_t(got);
        stream_.next_in = input_.data();
        stream_.avail_in = unsigned(got);
        return got > 0;
    }

    void readExactly(void* destination, size_t bytes) {
        stream_.next_out = static_cast<Bytef*>(destination);
        stream_.avail_out = unsigned(bytes);
        while (stream_.avail_out > 0) {
            if (finished_ || (stream_.avail_in == 0 && !refill()))
                throw IoError(path_, truncatedMessage(position_, stream_.avail_out, 0));
            uInt before = stream_.avail_out;
            int code = inflate(&stream_, Z_NO_FLUSH);
            position_ += before - stream_.avail_out;
            if (code == Z_STREAM_END)
                finished_ = true;
            else if (code != Z_OK && code != Z_BUF_ERROR)
                throw IoError(path_, std::string("corrupt zlib data: ") +
                                         (stream_.msg ? stream_.msg : "inflate failed"));
        }
    }

    std::string path_;
    FileHandle file_;
    uint64_t start_;
    std::vector<Bytef> input_;
    z_stream stream_{};
    bool initialised_ = false;
    bool finished_ = false;
    uint64_t filePosition_ = 0;
    uint64_t position_ = 0;
};

}  // namespace

std::unique_ptr<ByteReader> openPlainReader(const std::string& path, uint64_t start) {
    return std::make_unique<PlainReader>(path, start);
}

std::unique_ptr<ByteReader> openGzipReader(const std::string& path, uint64_t start) {
    return std::make_unique<GzipReader>(path, start);
}

std::unique_ptr<ByteReader> openInflateReader(const std::string& path, uint64_t start) {
    return std::make_unique<InflateReader>(path, start);
}

void requireFile(const std::string& path) {
    std::error_code error;
    auto status = std::filesystem::status(path, error);
    if (error || !std::filesystem::exists(status)) throw IoError(path, "no such file or directory");
    if (!std::filesystem::is_regular_file(status)) throw IoError(path, "not a regular file");
    if (::access(path.c_str(), R_OK) != 0) throw IoError(path, "cannot read: " + errnoText());
}

uint64_t fileSize(const std::string& path) {
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0) throw IoError(path, "cannot stat: " + errnoText());
    return uint64_t(info.st_size);
}

std::string readHead(const std::string& path, size_t bytes, bool gunzip) {
    std::string head(bytes, '\0');
    if (gunzip) {
        // gzread is transparent for data that is not gzip, so this is safe on any file.
        gzFile gz = gzopen(path.c_str(), "rb");
        if (!gz) throw IoError(path, "cannot open: " + errnoText());
        int got = gzread(gz, head.data(), unsigned(bytes));
        gzclose(gz);
        head.resize(size_t(std::max(got, 0)));
        return head;
    }
    FileHandle file(path);
    ssize_t got = ::pread(file.fd(), head.data(), bytes, 0);
    head.resize(size_t(std::max<ssize_t>(got, 0)));
    return head;
}

}  // namespace brickray::readers
