/// @file brick_reader.h
/// Where the residency manager's bricks come from: one brick read and decoded at a time, from
/// any thread. The manager's loader threads call it; tests put faults behind it.
#pragma once

#include <cstddef>

#include <brickray/bricking/brk_file.h>

namespace brickray {

/// Where bricks come from: thread-safe reads of one brick (checksum checked, decoded). Throws
/// IoError on a failed read, a short read or a checksum mismatch.
class BrickReader {
  public:
    virtual ~BrickReader() = default;
    /// Brick `index` of level `level`, decoded.
    virtual Brick read(int level, size_t index) const = 0;
};

/// Reads through BrkFile::readBrick.
class BrkFileReader : public BrickReader {
  public:
    explicit BrkFileReader(const BrkFile& file) : file_(file) {}
    Brick read(int level, size_t index) const override { return file_.readBrick(level, index); }

  private:
    const BrkFile& file_;
};

}  // namespace brickray
