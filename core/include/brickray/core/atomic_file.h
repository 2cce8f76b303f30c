/// @file atomic_file.h
/// Every file brickray writes goes through here: the bytes go to a unique temporary beside
/// the target (`<target>.tmp-XXXXXX`, made with mkstemp, so two processes writing
/// one target never share a temporary), and only a complete file is renamed onto the target.
/// Until commit() the destructor removes the temporary, so an error or an exception leaves
/// the previous file (or none) untouched. A kill -9 before the rename leaves the previous
/// file too, plus the stray temporary: brickray does not delete temporaries it did not make
/// (another process may be writing the same target), see docs/RELIABILITY.md.
#pragma once

#include <string>
#include <string_view>

namespace brickray {

/// How an AtomicFile is committed.
struct AtomicFileOptions {
    /// fsync the file before the rename and the folder after it, so that a power cut never
    /// leaves a torn file under the target name (costs a disk flush).
    bool sync = false;
    /// Replace an existing target (rename). When false the rename fails if the target
    /// appeared meanwhile (renameat2 RENAME_NOREPLACE) and the old file is kept.
    bool replace = true;
};

/// A temporary beside `target`, renamed onto it by commit(). Errors are IoError naming the
/// target.
class AtomicFile {
  public:
    /// Creates the temporary. Throws if the target's folder does not exist, the target is a
    /// folder, or the temporary cannot be made. A new file gets mode 0666 less the umask; a
    /// replaced file keeps its mode.
    explicit AtomicFile(std::string target, AtomicFileOptions options = {});
    /// Removes the temporary unless commit() succeeded.
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    /// Appends `bytes` at the current end of the temporary.
    void write(std::string_view bytes);
    /// fsync (if options.sync), close and rename onto the target. After a failure the
    /// temporary is removed by the destructor and the target is as it was.
    void commit();

    /// The file descriptor of the temporary (for pwrite), -1 after commit().
    int fd() const { return fd_; }
    /// Where the bytes go until commit(), for writers that open files by name.
    const std::string& temporaryPath() const { return tmp_; }
    const std::string& target() const { return target_; }

  private:
    std::string target_, tmp_;
    AtomicFileOptions options_;
    int fd_ = -1;
    bool committed_ = false;
};

/// Writes `bytes` to `target` through an AtomicFile: the target is the complete new file or
/// the previous one, never a part.
void writeFileAtomically(const std::string& target, std::string_view bytes,
                         AtomicFileOptions options = {});

}  // namespace brickray
