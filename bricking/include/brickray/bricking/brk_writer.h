/// @file brk_writer.h
/// Bricking into a .brk file, slab by slab. The source is read once, in increasing z, one brick
/// row at a time; each level keeps only the B + 2A planes of its current brick row, and level
/// k+1 is made from level k's planes as they pass (a cascade of per-level bricker
/// states), so peak memory depends on X*Y, B, A and the level count, never on Z
/// (docs/FORMAT.md gives the bound). Bricks of a row are cut, classified, encoded and
/// checksummed in parallel; the file's bytes do not depend on thread timing.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <brickray/bricking/brk_format.h>
#include <brickray/bricking/volume_source.h>

namespace brickray {

/// Called with (level-0 source bytes read, total) as bricking advances.
using BrickingProgress = std::function<void(uint64_t done, uint64_t total)>;

/// How to brick.
struct BrickingOptions {
    int brickSize = 32;  ///< B
    int apron = 1;       ///< A (>= 1: the region min/max border needs one apron voxel)
    int regionSize = 8;  ///< R: a power of two dividing B
    brk::Codec codec = brk::Codec::Zstd;
    int codecLevel = 1;  ///< zstd level (1..19); ignored by the other codecs
    /// The coarse-level filter; unset: chosen from the field, mean for a level set (it keeps the
    /// zero crossing in place), max otherwise (it keeps thin bright features).
    std::optional<brk::LodFilter> lodFilter;
    /// Treat the volume as a signed distance field whatever the source says (see
    /// VolumeSource::levelSet); recorded in the file.
    bool levelSet = false;
    int maxLevels = 0;  ///< 0: down to a single brick
    uint32_t payloadAlignment = brk::kDefaultPayloadAlignment;
    bool overwrite = false;  ///< replace an existing output (otherwise it is an error)
    /// Sparse sources too through windows of dense z-planes (as dense sources), not of xy tiles
    /// that follow what is occupied. Both write the same bytes; this one is the reference.
    bool slabPath = false;
    bool syncToDisk = true;  ///< fsync before the rename, so a crash never leaves a torn file
    /// The resident memory (bytes) the process may reach while bricking a dense source; 0: a
    /// quarter of the machine's RAM. Where one pass of whole planes would not fit, each level
    /// is bricked in its own pass, in bands of brick rows along y as tall as fit, and passes
    /// its downsampled voxels to the next through a temporary file beside the output. The
    /// bricks are the same either way; only the payloads' order in the file differs. Sparse
    /// sources follow what is occupied instead (a too small limit is an InputError naming
    /// what would fit).
    uint64_t memoryLimit = 0;
    /// Bands of this many brick rows (rounded up to an even count) whatever the memory limit
    /// says; 0: as the limit decides. For tests, which must compare bands with one pass.
    int bandBricks = 0;
    BrickingProgress progress;
};

/// What brickVolumeToFile produced.
struct BrickingResult {
    int levels = 0;
    uint64_t fileBytes = 0;
    uint64_t sourceBytes = 0;  ///< level-0 voxels x storage type size
    int bandPasses = 0;        ///< passes over bands of rows (0: one pass of whole planes)
};

/// Number of levels for a volume: level k+1 halves level k (ceil) until one brick holds it.
int brkLevelCount(glm::ivec3 dims, int brickSize, int maxLevels = 0);

/// Bricks `source` into `path`: writes `path`.tmp-XXXXXX in the same folder and renames it on
/// success; on any failure removes the temporary and throws (IoError naming the file and the
/// problem, InputError for bad options). Refuses an existing `path` unless overwrite.
BrickingResult brickVolumeToFile(VolumeSource& source, const std::string& path,
                                 const BrickingOptions& options = {});

}  // namespace brickray
