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

/// What a file that is not a regular file is, for messages.
std::string kindOf(mode_t mode) {
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "an unknown kind of file";
}

/// A regular file's descriptor, closed on destruction. Opened without blocking and checked
/// with fstat, so that a FIFO or a device put in a file's place after requireFile() is refused
/// instead of blocking the open or being read without end.
class FileHandle {
  public:
    explicit FileHandle(const std::string& path)
        : fd_(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)) {
        if (fd_ < 0) throw IoError(path, "cannot open: " + errnoText());
        struct stat info {};
        if (::fstat(fd_, &info) != 0 || !S_ISREG(info.st_mode)) {
            ::close(fd_);
            throw IoError(path, "is " + kindOf(info.st_mode) + ", not a regular file");
        }
        // A regular file's reads ignore the flag; cleared so that the descriptor is ordinary.
        ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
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

namespace {

/// Why `path` cannot be read as a regular file, or "" when it can.
std::string fileProblem(const std::string& path) {
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0)
        return errno == ENOENT || errno == ENOTDIR ? "no such file or directory"
                                                   : "cannot stat: " + errnoText();
    if (!S_ISREG(info.st_mode)) return "is " + kindOf(info.st_mode) + ", not a regular file";
    if (::access(path.c_str(), R_OK) != 0) return "cannot read: " + errnoText();
    return "";
}

}  // namespace

void requireFile(const std::string& path) {
    std::string problem = fileProblem(path);
    if (!problem.empty()) throw IoError(path, problem);
}

std::string dataFilePath(const std::string& header, const std::string& name) {
    // A NUL would end the name early for open(); other control bytes are no file name either.
    if (std::any_of(name.begin(), name.end(), [](char c) { return uint8_t(c) < 0x20; }))
        throw IoError(header, "data file name '" + printable(name) + "' holds control characters");
    std::string path = resolveRelative(parentFolder(header), name);
    std::string problem = fileProblem(path);
    if (!problem.empty()) throw IoError(path, problem + " (the data file named by " + header + ")");
    return path;
}

uint64_t fileSize(const std::string& path) {
    struct stat info {};
    if (::stat(path.c_str(), &info) != 0) throw IoError(path, "cannot stat: " + errnoText());
    return uint64_t(info.st_size);
}

std::string readHead(const std::string& path, size_t bytes, bool gunzip) {
    std::string head(bytes, '\0');
    FileHandle file(path);
    if (gunzip) {
        // gzread is transparent for data that is not gzip, so this is safe on any file.
        gzFile gz = gzdopen(file.fd(), "rb");
        if (!gz) throw IoError(path, "cannot open gzip stream");
        file.release();
        int got = gzread(gz, head.data(), unsigned(bytes));
        gzclose(gz);
        head.resize(size_t(std::max(got, 0)));
        return head;
    }
    ssize_t got = ::pread(file.fd(), head.data(), bytes, 0);
    head.resize(size_t(std::max<ssize_t>(got, 0)));
    return head;
}

}  // namespace brickray::readers
