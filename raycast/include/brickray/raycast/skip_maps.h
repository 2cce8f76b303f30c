/// @file skip_maps.h
/// Empty-space skipping structures at region granularity (ARCHITECTURE.md, "Empty-space skipping"):
/// occupancy from region min/max and the transfer function, Chebyshev distance maps (isotropic, and
/// one per ray octant), and the comparison methods. CPU builders here are the exact oracle of the
/// GPU builder (gpu_skip_maps.h); a brute-force transform is the oracle of both.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/bricking/region_minmax.h>

namespace brickray {

/// How the ray caster skips empty space.
enum class SkipMethod {
    None,             ///< sample every lattice point
    Bricks,           ///< skip whole bricks with no occupied region (page-table granularity)
    Occupancy,        ///< step one empty region at a time (Kruger and Westermann)
    Chebyshev,        ///< leap through the isotropic Chebyshev distance map
    ChebyshevAniso,   ///< leap through the distance map of the ray's octant
    VoxelClassified,  ///< the paper's occupancy (some voxel has alpha > 0) + isotropic map; lossy
};
SkipMethod parseSkipMethod(std::string_view name);  ///< throws InputError
std::string_view skipMethodName(SkipMethod method);

/// Flags (1 = occupied) per table entry: alpha > 0. Its prefix sum answers "is alpha > 0
/// anywhere in [lo, hi]" in O(1).
std::vector<uint32_t> alphaPrefixSum(const std::vector<glm::vec4>& table);

/// The table index range a value interval [cLo, cHi] (transfer-function coordinates, clamped to
/// [0,1]) can touch under linear interpolation, widened by a small margin against rounding.
glm::ivec2 tableRange(float cLo, float cHi, int tableSize);

/// Region occupancy for DVR: region occupied iff alpha > 0 anywhere in its [min, max] mapped by
/// c = v * scale + offset (data units to transfer-function coordinates).
std::vector<uint8_t> occupancyFromMinMax(const RegionGrid& grid,
                                         const std::vector<uint32_t>& prefix, float scale,
                                         float offset);
/// Region occupancy for DVR with a 2D transfer function: region occupied iff alpha > 0
/// anywhere in [c(min), c(max)] x [0, gBound] of the table, looked up in its summed-area table
/// (alphaSummedArea() in transfer_function_2d.h). gBound = (max - min) * gradientBoundScale in
/// gradient coordinates, with gradientBoundScale = sqrt(3) / (2h) / gradientMax: the bound on the
/// tetrahedron gradient of any sample whose footprint lies in [min, max].
std::vector<uint8_t> occupancyFromMinMax2D(const RegionGrid& grid,
                                           const std::vector<uint32_t>& summedArea, float scale,
                                           float offset, float gradientBoundScale);
/// Region occupancy for an isosurface at data value `iso`: min <= iso <= max.
std::vector<uint8_t> occupancyForIso(const RegionGrid& grid, float iso);

/// Octant of a direction: bit 0 set when x < 0, bit 1 when y < 0, bit 2 when z < 0.
/// A negative zero counts as positive, as in the shader.
int directionOctant(glm::vec3 d);

/// Isotropic Chebyshev distance (in regions) to the nearest occupied region, by the separable
/// three-pass transform, clamped to 255 ("at least this far", BR_MAX_DISTANCE of br_shared.h).
/// `octant` < 0: isotropic; 0..7: only occupied regions in that forward octant count (one-sided
/// passes).
std::vector<uint8_t> chebyshevDistance(const std::vector<uint8_t>& occupancy, glm::ivec3 dims,
                                       int octant = -1);

/// Brute force of the same (the oracle): O(n^2).
std::vector<uint8_t> chebyshevDistanceBruteForce(const std::vector<uint8_t>& occupancy,
                                                 glm::ivec3 dims, int octant = -1);

}  // namespace brickray
