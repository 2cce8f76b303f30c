/// @file brk_verify.cpp
/// verifyBrkFile: re-derives everything the writer derived, from the file alone, in bounded
/// memory. Each level's interiors are read back plane by plane from its bricks (one brick row
/// decoded at a time, payload checksums checked by readBrick); the planes go through the same
/// PlaneWindow / gatherBrick / Downsampler code as the writer, but in float (the formulation
/// FORMAT.md states; the writer keeps the storage type, so this also checks that they agree), so
/// that
///  - every stored brick is compared voxel by voxel with the block recut from its neighbours'
///    interiors (the apron, clamped at the border),
///  - every Data brick's stored regions are recomputed from the stored brick (an Empty or
///    Constant brick stores none: its regions are its constant by definition),
///  - every voxel of level k+1 is compared with the filter applied to level k.
#include <brickray/bricking/brk_file.h>

#include <cstring>
#include <deque>
#include <optional>
#include <sstream>

#include <tbb/parallel_for.h>

#include <brickray/core/error.h>

#include "brk_slabs.h"

namespace brickray {
namespace {

std::string coords(glm::ivec3 v) {
    return "(" + std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z) + ")";
}

std::string valueText(float v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

bool sameBits(float a, float b) {
    return std::memcmp(&a, &b, sizeof(float)) == 0;
}

/// Interior planes of one level, decoded one brick row at a time. The decoded bricks of a row
/// are kept until the comparer takes them (it needs them one row later, once the next row's
/// first apron planes have arrived).
class LevelPlaneReader {
  public:
    LevelPlaneReader(const BrkFile& file, int level)
        : file_(file),
          level_(level),
          layout_(file.layout(level)),
          planeVoxels_(size_t(layout_.volumeDims.x) * size_t(layout_.volumeDims.y)),
          planes_(size_t(layout_.brickSize) * planeVoxels_) {}

    const float* plane(int z) {
        int row = z / layout_.brickSize;
        if (row != loadedRow_) loadRow(row);
        return planes_.data() + size_t(z - row * layout_.brickSize) * planeVoxels_;
    }

    std::vector<Brick> takeRow(int row) {
        BR_CHECK(!rows_.empty() && rows_.front().first == row);
        std::vector<Brick> bricks = std::move(rows_.front().second);
        rows_.pop_front();
        return bricks;
    }

  private:
    void loadRow(int row) {
        BR_CHECK_EQ(row, loadedRow_ + 1);
        glm::ivec3 grid = layout_.gridDims();
        size_t perRow = size_t(grid.x) * size_t(grid.y), first = layout_.brickIndex({0, 0, row});
        std::vector<Brick> bricks(perRow);
        tbb::parallel_for(size_t(0), perRow, [&](size_t i) {
            bricks[i] = file_.readBrick(level_, first + i);
            copyInterior(bricks[i], layout_.brickCoord(first + i));
        });
        rows_.emplace_back(row, std::move(bricks));
        loadedRow_ = row;
    }

    void copyInterior(const Brick& brick, glm::ivec3 b) {
        glm::ivec3 origin = layout_.brickOrigin(b), size = layout_.interiorSize(b);
        size_t dimsX = size_t(layout_.volumeDims.x);
        VoxelType type = file_.metadata().desc.type;
        for (int z = 0; z < size.z; ++z)
            for (int y = 0; y < size.y; ++y) {
                float* out = planes_.data() + size_t(z) * planeVoxels_ +
                             size_t(origin.y + y) * dimsX + size_t(origin.x);
                size_t s = layout_.interiorIndex({0, y, z});
                for (int x = 0; x < size.x; ++x)
                    out[x] = brick.kind == BrickKind::Data
                                 ? decodeVoxel(type, brick.payload.data(), s + size_t(x))
                                 : brick.constant;
            }
    }

    const BrkFile& file_;
    int level_;
    BrickLayout layout_;
    size_t planeVoxels_;
    std::vector<float> planes_;
    int loadedRow_ = -1;
    std::deque<std::pair<int, std::vector<Brick>>> rows_;
};

class Verifier {
  public:
    Verifier(const BrkFile& file, const BrkVerifyProgress& progress)
        : file_(file), progress_(progress) {
        const BrkMetadata& m = file.metadata();
        for (int k = 0; k < file.levelCount(); ++k) {
            const BrickLayout& layout = file.layout(k);
            levels_.emplace_back(file, k, layout);
            if (k + 1 < file.levelCount())
                levels_.back().downsampler.emplace(layout.volumeDims, m.lodFilter, m.desc.type,
                                                   false);
        }
    }

    BrkVerifyReport run() {
        glm::ivec3 dims = file_.layout(0).volumeDims;
        uint64_t planeBytes =
            uint64_t(dims.x) * uint64_t(dims.y) * voxelTypeSize(file_.metadata().desc.type);
        for (int z = 0; z < dims.z; ++z) {
            planeArrived(0, z, levels_[0].reader.plane(z));
            if (progress_) progress_(uint64_t(z + 1) * planeBytes, uint64_t(dims.z) * planeBytes);
        }
        return report_;
    }

  private:
    struct Level {
        Level(const BrkFile& file, int k, const BrickLayout& l)
            : layout(l), reader(file, k), window(l.volumeDims, l.storedEdge(), false) {}
        BrickLayout layout;
        LevelPlaneReader reader;
        brk::PlaneWindow<float> window;
        std::optional<brk::Downsampler<float>> downsampler;
        int nextRow = 0;
    };

    void fail(const std::string& what) const { throw IoError(file_.path(), what); }

    void planeArrived(size_t k, int z, const float* plane) {
        Level& level = levels_[k];
        size_t n = level.window.planeVoxels();
        BR_CHECK(level.window.hasRoomUpTo(z));
        std::memcpy(level.window.values(z), plane, n * sizeof(float));
        level.window.commit(1);
        if (level.downsampler && level.downsampler->push(z, level.window.plane(z), nullptr)) {
            int coarseZ = z / 2;
            const float* stored = levels_[k + 1].reader.plane(coarseZ);
            checkCoarsePlane(k + 1, coarseZ, level.downsampler->coarse(), stored);
            planeArrived(k + 1, coarseZ, stored);
        }
        brk::forEachCompleteRow(level.layout, level.window, level.nextRow,
                                [&] { checkRow(k, level); });
    }

    void checkCoarsePlane(size_t k, int z, const float* expected, const float* stored) {
        const BrickLayout& layout = levels_[k].layout;
        size_t n = size_t(layout.volumeDims.x) * size_t(layout.volumeDims.y);
        for (size_t i = 0; i < n; ++i) {
            if (sameBits(expected[i], stored[i])) continue;
            glm::ivec3 v(int(i % size_t(layout.volumeDims.x)), int(i / size_t(layout.volumeDims.x)),
                         z);
            fail("level " + std::to_string(k) + " voxel " + coords(v) + " in brick " +
                 coords(v / layout.brickSize) + " is " + valueText(stored[i]) + ", the " +
                 std::string(brk::lodFilterName(file_.metadata().lodFilter)) + " of level " +
                 std::to_string(k - 1) + " gives " + valueText(expected[i]));
        }
        report_.lodVoxels += n;
    }

    void checkRow(size_t k, Level& level) {
        std::vector<Brick> stored = level.reader.takeRow(level.nextRow);
        const BrickLayout& layout = level.layout;
        int bz = level.nextRow;
        size_t firstBrick = layout.brickIndex({0, 0, bz});
        RegionGrid rowGrid = brk::rowRegionGrid(layout, bz, file_.metadata().regionSize);
        std::vector<std::string> problems(stored.size());
        tbb::parallel_for(size_t(0), stored.size(), [&](size_t i) {
            problems[i] =
                checkBrick(k, level, layout.brickCoord(firstBrick + i), stored[i], rowGrid);
        });
        for (size_t i = 0; i < stored.size(); ++i) {
            if (!problems[i].empty()) fail(problems[i]);
            report_.bricks++;
            if (stored[i].kind == BrickKind::Data)
                report_.payloadBytes += file_.record(int(k), firstBrick + i).storedSize;
        }
        checkRegions(k, firstBrick, rowGrid);
    }

    /// The stored block against the block recut from the interiors; "" when they agree.
    std::string checkBrick(size_t k, const Level& level, glm::ivec3 b, const Brick& brick,
                           RegionGrid& rowGrid) const {
        const BrickLayout& layout = level.layout;
        VoxelType type = file_.metadata().desc.type;
        std::vector<float> expected(layout.storedVoxels());
        brk::gatherBrick(level.window, layout, b, expected.data());
        std::string name = "brick " + coords(b) + " of level " + std::to_string(k);
        for (size_t i = 0; i < expected.size(); ++i) {
            float v = brick.kind == BrickKind::Data ? decodeVoxel(type, brick.payload.data(), i)
                                                    : brick.constant;
            if (sameBits(v, expected[i])) continue;
            glm::ivec3 s = layout.storedCoord(i);
            glm::ivec3 g =
                glm::clamp(layout.storedOrigin(b) + s, glm::ivec3(0), layout.volumeDims - 1);
            return name + ": stored voxel " + coords(s) + " is " + valueText(v) + ", voxel " +
                   coords(g) + " of its neighbourhood is " + valueText(expected[i]) +
                   " (apron or interior mismatch)";
        }
        if (brick.kind == BrickKind::Data && brk::allSameBits(expected.data(), expected.size()))
            return name + ": stored as data but every voxel is " + valueText(expected[0]) +
                   " (should be constant)";
        accumulateBrickRegions(brick, {b.x, b.y, 0}, layout, type, rowGrid);
        return {};
    }

    /// The stored regions of the row's Data bricks against those recomputed into `rowGrid`
    /// ((+inf, -inf) past the box).
    void checkRegions(size_t k, size_t firstBrick, const RegionGrid& rowGrid) {
        const BrickLayout& layout = levels_[k].layout;
        const int perBrick = layout.brickSize / rowGrid.regionSize;
        std::vector<glm::vec2> expected;
        for (size_t i = 0; i < size_t(layout.gridDims().x) * size_t(layout.gridDims().y); ++i) {
            if (file_.record(int(k), firstBrick + i).kind != uint8_t(BrickKind::Data)) continue;
            std::span<const glm::vec2> stored = file_.dataBrickRegions(int(k), firstBrick + i);
            expected.clear();
            brk::appendBrickRegions(rowGrid, brk::rowBrick(layout, i), layout.brickSize, expected);
            for (size_t j = 0; j < stored.size(); ++j) {
                glm::vec2 a = stored[j], e = expected[j];
                if (sameBits(a.x, e.x) && sameBits(a.y, e.y)) continue;
                glm::ivec3 local(int(j) % perBrick, int(j) / perBrick % perBrick,
                                 int(j) / (perBrick * perBrick));
                glm::ivec3 b = layout.brickCoord(firstBrick + i);
                fail("region " + coords(b * perBrick + local) + " of level " + std::to_string(k) +
                     " (in brick " + coords(b) + ") stores [" + valueText(a.x) + ", " +
                     valueText(a.y) + "], its brick gives [" + valueText(e.x) + ", " +
                     valueText(e.y) + "]");
            }
            report_.regions += stored.size();
        }
    }

    const BrkFile& file_;
    const BrkVerifyProgress& progress_;
    std::deque<Level> levels_;  // deque: Level holds references and must not move
    BrkVerifyReport report_;
};

}  // namespace

BrkVerifyReport verifyBrkFile(const std::string& path, const BrkVerifyProgress& progress) {
    BrkFile file(path);
    return Verifier(file, progress).run();
}

}  // namespace brickray
