// CPU skip-map builders. Each mirrors a compute shader in shaders/skip_*.comp statement by
// statement (same float arithmetic for occupancy, same integer sweeps for distances), so that
// GPU and CPU maps agree exactly and the brute-force transform checks both.
#include <brickray/raycast/skip_maps.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <br_shared.h>
#include <brickray/core/error.h>
#include <brickray/raycast/transfer_function_2d.h>

namespace brickray {
namespace {

size_t linear(glm::ivec3 p, glm::ivec3 dims) {
    return (size_t(p.z) * size_t(dims.y) + size_t(p.y)) * size_t(dims.x) + size_t(p.x);
}

/// One pass of the separable transform along `axis` over every scanline. `in` holds distances
/// (pass 0: occupancy turned into 0 / BR_MAX_DISTANCE); `dir` is 0 (both sides), +1 or -1 (only
/// occupied regions ahead in that direction count).
std::vector<uint8_t> pass(const std::vector<uint8_t>& in, glm::ivec3 dims, int axis, int dir,
                          bool first) {
    std::vector<uint8_t> out(in.size());
    glm::ivec3 lineDims = dims;
    lineDims[axis] = 1;
    int n = dims[axis];
    for (int c = 0; c < lineDims.z; ++c)
        for (int b = 0; b < lineDims.y; ++b)
            for (int a = 0; a < lineDims.x; ++a) {
                glm::ivec3 p(a, b, c);
                auto at = [&](int k) {
                    glm::ivec3 q = p;
                    q[axis] = k;
                    return linear(q, dims);
                };
                for (int k = 0; k < n; ++k) {
                    int best = shared::BR_MAX_DISTANCE;
                    // min over offsets m of max(|m|, D(k + m)), stopping once |m| >= best.
                    for (int m = 0; m < best; ++m) {
                        for (int s : {1, -1}) {
                            if ((dir != 0 && s != dir) || (dir == 0 && m == 0 && s == -1)) continue;
                            int q = k + s * m;
                            if (q < 0 || q >= n) continue;
                            int dq = first ? (in[at(q)] ? 0 : shared::BR_MAX_DISTANCE) : in[at(q)];
                            best = std::min(best, std::max(m, dq));
                        }
                    }
                    out[at(k)] = uint8_t(best);
                }
            }
    return out;
}

int octantDir(int octant, int axis) {
    return octant < 0 ? 0 : ((octant >> axis) & 1) ? -1 : 1;
}

}  // namespace

SkipMethod parseSkipMethod(std::string_view name) {
    for (SkipMethod m :
         {SkipMethod::None, SkipMethod::Bricks, SkipMethod::Occupancy, SkipMethod::Chebyshev,
          SkipMethod::ChebyshevAniso, SkipMethod::VoxelClassified})
        if (skipMethodName(m) == name) return m;
    throw InputError(
        "unknown skipping method '" + std::string(name) +
        "' (expected none, bricks, occupancy, chebyshev, chebyshev-aniso or voxel-classified)");
}

std::string_view skipMethodName(SkipMethod m) {
    switch (m) {
        case SkipMethod::None:
            return "none";
        case SkipMethod::Bricks:
            return "bricks";
        case SkipMethod::Occupancy:
            return "occupancy";
        case SkipMethod::Chebyshev:
            return "chebyshev";
        case SkipMethod::ChebyshevAniso:
            return "chebyshev-aniso";
        case SkipMethod::VoxelClassified:
            return "voxel-classified";
    }
    return "?";
}

std::vector<uint32_t> alphaPrefixSum(const std::vector<glm::vec4>& table) {
    std::vector<uint32_t> prefix(table.size() + 1, 0);
    for (size_t i = 0; i < table.size(); ++i)
        prefix[i + 1] = prefix[i] + (table[i].a > 0.0f ? 1u : 0u);
    return prefix;
}

glm::ivec2 tableRange(float cLo, float cHi, int tableSize) {
    // The margin (float, as in the shader) covers float rounding between this and the shader.
    float last = float(tableSize - 1);
    float lo = std::floor(std::clamp(cLo, 0.0f, 1.0f) * last - shared::BR_OCCUPANCY_MARGIN);
    float hi = std::ceil(std::clamp(cHi, 0.0f, 1.0f) * last + shared::BR_OCCUPANCY_MARGIN);
    return {std::clamp(int(lo), 0, tableSize - 1), std::clamp(int(hi), 0, tableSize - 1)};
}

std::vector<uint8_t> occupancyFromMinMax(const RegionGrid& grid,
                                         const std::vector<uint32_t>& prefix, float scale,
                                         float offset) {
    int size = int(prefix.size()) - 1;
    std::vector<uint8_t> occ(grid.minMax.size(), 0);
    for (size_t i = 0; i < occ.size(); ++i) {
        glm::vec2 mm = grid.minMax[i];
        if (!(mm.x <= mm.y)) continue;  // no value
        glm::ivec2 r = tableRange(mm.x * scale + offset, mm.y * scale + offset, size);
        occ[i] = prefix[size_t(r.y) + 1] - prefix[size_t(r.x)] > 0 ? 1 : 0;
    }
    return occ;
}

std::vector<uint8_t> occupancyFromMinMax2D(const RegionGrid& grid,
                                           const std::vector<uint32_t>& summedArea, float scale,
                                           float offset, float gradientBoundScale) {
    const int V = TransferFunction2D::kValues, G = TransferFunction2D::kGradients;
    BR_CHECK_EQ(summedArea.size(), size_t(V + 1) * size_t(G + 1));
    std::vector<uint8_t> occ(grid.minMax.size(), 0);
    for (size_t i = 0; i < occ.size(); ++i) {
        glm::vec2 mm = grid.minMax[i];
        if (!(mm.x <= mm.y)) continue;  // no value
        glm::ivec2 v = tableRange(mm.x * scale + offset, mm.y * scale + offset, V);
        // Rows from 0: a region's samples may have any gradient from 0 up to the bound.
        int g = tableRange(0.0f, (mm.y - mm.x) * gradientBoundScale, G).y;
        size_t w = size_t(V) + 1, top = size_t(g + 1) * w;
        uint32_t count = summedArea[top + size_t(v.y) + 1] - summedArea[top + size_t(v.x)] -
                         summedArea[size_t(v.y) + 1] + summedArea[size_t(v.x)];
        occ[i] = count > 0 ? 1 : 0;
    }
    return occ;
}

std::vector<uint8_t> occupancyForIso(const RegionGrid& grid, float iso) {
    std::vector<uint8_t> occ(grid.minMax.size(), 0);
    for (size_t i = 0; i < occ.size(); ++i)
        occ[i] = grid.minMax[i].x <= iso && iso <= grid.minMax[i].y;
    return occ;
}

int directionOctant(glm::vec3 d) {
    return (d.x < 0.0f ? 1 : 0) | (d.y < 0.0f ? 2 : 0) | (d.z < 0.0f ? 4 : 0);
}

std::vector<uint8_t> chebyshevDistance(const std::vector<uint8_t>& occupancy, glm::ivec3 dims,
                                       int octant) {
    BR_CHECK_EQ(occupancy.size(), size_t(dims.x) * size_t(dims.y) * size_t(dims.z));
    std::vector<uint8_t> d = pass(occupancy, dims, 0, octantDir(octant, 0), true);
    d = pass(d, dims, 1, octantDir(octant, 1), false);
    return pass(d, dims, 2, octantDir(octant, 2), false);
}

std::vector<uint8_t> chebyshevDistanceBruteForce(const std::vector<uint8_t>& occupancy,
                                                 glm::ivec3 dims, int octant) {
    std::vector<glm::ivec3> occupied;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x)
                if (occupancy[linear({x, y, z}, dims)]) occupied.emplace_back(x, y, z);
    std::vector<uint8_t> out(occupancy.size());
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                glm::ivec3 p(x, y, z);
                int best = shared::BR_MAX_DISTANCE;
                for (glm::ivec3 q : occupied) {
                    glm::ivec3 delta = q - p;
                    bool ahead = true;
                    for (int a = 0; a < 3; ++a) ahead &= octantDir(octant, a) * delta[a] >= 0;
                    if (!ahead) continue;
                    glm::ivec3 ad = glm::abs(delta);
                    best = std::min(best, std::max(ad.x, std::max(ad.y, ad.z)));
                }
                out[linear(p, dims)] = uint8_t(best);
            }
    return out;
}

}  // namespace brickray
