// Temporary-and-rename output (atomic_file.h). POSIX calls rather than std::ofstream: the
// temporary must be made exclusively (mkstemp) and fsynced, and errno gives the reason.
#include <brickray/core/atomic_file.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <brickray/core/error.h>

namespace brickray {
namespace {

std::string errnoText() {
    return std::strerror(errno);
}

std::string folderOf(const std::string& path) {
    std::filesystem::path parent = std::filesystem::path(path).parent_path();
    return parent.empty() ? "." : parent.string();
}

/// The process umask without changing it (umask(2) would, racing other threads' creates):
/// Linux reports it in /proc/self/status; 022 where it does not.
mode_t currentUmask() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("Umask:", 0) == 0) return mode_t(std::stoul(line.substr(6), nullptr, 8));
    return 022;
}

/// The mode the finished file gets: that of the file it replaces, else what open(2) would
/// give a new file (mkstemp makes 0600, too strict for images and volumes people share).
mode_t outputMode(const std::string& target) {
    struct stat st;
    if (::stat(target.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return st.st_mode & 07777;
    static const mode_t umask = currentUmask();
    return 0666 & ~umask;
}

void syncFolder(const std::string& folder) {
    int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;  // the rename is done; a folder we cannot open cannot be synced either
    ::fsync(fd);
    ::close(fd);
}

}  // namespace

AtomicFile::AtomicFile(std::string target, AtomicFileOptions options)
    : target_(std::move(target)), options_(options) {
    std::error_code ec;
    std::string folder = folderOf(target_);
    if (!std::filesystem::is_directory(folder, ec))
        throw IoError(target_, "output directory does not exist");
    if (std::filesystem::is_directory(target_, ec)) throw IoError(target_, "output is a directory");
    std::string name = target_ + ".tmp-XXXXXX";
    std::vector<char> buffer(name.begin(), name.end());
    buffer.push_back('\0');
    fd_ = ::mkostemp(buffer.data(), O_CLOEXEC);
    if (fd_ < 0)
        throw IoError(target_,
                      "cannot create a temporary file in '" + folder + "': " + errnoText());
    tmp_ = buffer.data();
    ::fchmod(fd_, outputMode(target_));
}

AtomicFile::~AtomicFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_ && !tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFile::write(std::string_view bytes) {
    if (fd_ < 0) throw IoError(target_, "write after commit");
    while (!bytes.empty()) {
        ssize_t n = ::write(fd_, bytes.data(), bytes.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            if (n == 0) errno = ENOSPC;  // a write that makes no progress: the disk is full
            throw IoError(
                target_, "cannot write " + std::to_string(bytes.size()) + " bytes: " + errnoText());
        }
        bytes.remove_prefix(size_t(n));
    }
}

void AtomicFile::commit() {
    if (fd_ < 0) throw IoError(target_, "committed twice");
    // ENOSPC can surface only at fsync or close on some file systems: both are checked.
    if (options_.sync && ::fsync(fd_) != 0)
        throw IoError(target_, "cannot flush to disk: " + errnoText());
    int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw IoError(target_, "cannot close: " + errnoText());
    int rc = options_.replace
                 ? ::rename(tmp_.c_str(), target_.c_str())
                 : ::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE);
    if (rc != 0 && errno == EEXIST)
        throw IoError(target_, "output appeared while writing (not overwritten)");
    if (rc != 0) throw IoError(target_, "cannot rename the temporary into place: " + errnoText());
    committed_ = true;
    if (options_.sync) syncFolder(folderOf(target_));
}

void writeFileAtomically(const std::string& target, std::string_view bytes,
                         AtomicFileOptions options) {
    AtomicFile file(target, options);
    file.write(bytes);
    file.commit();
}

}  // namespace brickray
