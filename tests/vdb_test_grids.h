/// @file vdb_test_grids.h
/// OpenVDB grids for the tests, described without OpenVDB types and written as .vdb files by
/// one object (vdb_test_grids.cpp), so that OpenVDB's templates are compiled once for every
/// suite instead of once per suite.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace brickray::test {

/// The value type of a test grid (openvdb::BoolGrid, FloatGrid, DoubleGrid, Int32Grid).
enum class VdbType { Bool, Float, Double, Int32 };

/// A sparse grid built by a list of tree edits, applied in order.
struct VdbGrid {
    /// One edit: an active voxel, an inactive voxel, or a tile of 8^level... at a level.
    struct Edit {
        enum Kind { On, Off, Tile } kind;
        glm::ivec3 at;
        double value;  ///< converted to the grid's type (a float NaN's payload survives)
        int tileLevel = 0;
        bool tileActive = true;
    };
    std::string name;
    VdbType type = VdbType::Float;
    double background = 0.0;
    double voxelSize = 1.0;
    std::vector<Edit> edits;

    /// tree.setValueOn(at, value)
    VdbGrid& on(glm::ivec3 at, double value);
    /// tree.setValueOff(at, value)
    VdbGrid& off(glm::ivec3 at, double value);
    /// tree.addTile(level, at, value, active)
    VdbGrid& tile(int level, glm::ivec3 at, double value, bool active);
};

/// Writes `grids` to one .vdb file at `path`.
void writeVdb(const std::string& path, const std::vector<VdbGrid>& grids);

/// Writes openvdb::tools::createLevelSetPlatonic<FloatGrid>(faces, scale, center, voxelSize,
/// halfWidth), named `name`, to `path`.
void writePlatonicLevelSet(const std::string& path, const std::string& name, int faces, float scale,
                           glm::vec3 center, float voxelSize, float halfWidth);

/// Writes a float grid of a 3x4x5 block of active voxels from index (0,0,0), named "turned",
/// whose linear transform sends index axis a to direction[a] * spacing[a] and index (0,0,0)
/// to `firstCentre`.
void writeTurnedVdbGrid(const std::string& path, const glm::dmat3& direction, glm::dvec3 spacing,
                        glm::dvec3 firstCentre);

}  // namespace brickray::test
