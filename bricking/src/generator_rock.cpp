/// @file generator_rock.cpp
/// The rock generator: fractal gradient noise a plane at a time, hashed from the lattice with
/// its own integer hash (portable, unlike std distributions).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "generator_fields.h"

namespace brickray::gen {
namespace {

uint32_t mixBits(uint32_t h) {  // MurmurHash3's finaliser
    h = (h ^ (h >> 16)) * 0x85ebca6bu;
    h = (h ^ (h >> 13)) * 0xc2b2ae35u;
    return h ^ (h >> 16);
}

uint32_t hashLattice(int x, int y, int z, uint32_t seed) {
    uint32_t h = mixBits(seed ^ (uint32_t(x) * 0x9e3779b1u));
    h = mixBits(h ^ (uint32_t(y) * 0x85ebca77u));
    return mixBits(h ^ (uint32_t(z) * 0xc2b2ae3du));
}

// ---- rock: gradient noise, a plane at a time ----------------------------------------------

/// Fractal gradient (Perlin) noise evaluated one z-plane at a time. Its interpolation is
/// linear in each axis, so the z step is done once per lattice column of the plane, leaving
/// a 2D interpolation of four linear functions per voxel: a few multiply-adds per octave.
class PlaneNoise {
  public:
    PlaneNoise(glm::ivec2 planeDims, float baseCellVoxels, int octaveCount, uint32_t seed)
        : planeDims_(planeDims) {
        float amplitude = 1.0f, cellVoxels = baseCellVoxels, totalAmplitude = 0.0f;
        for (int o = 0; o < octaveCount; ++o) {
            // Shifts keep the octaves' lattice points (where Perlin noise is 0) apart.
            float shift = 0.37f + 0.29f * float(o);
            octaves_.push_back({cellVoxels, amplitude, shift, mixBits(seed + uint32_t(o)),
                                axisSamples(planeDims.x, cellVoxels, shift),
                                axisSamples(planeDims.y, cellVoxels, shift)});
            totalAmplitude += amplitude;
            gradientPerVoxel_ += amplitude / cellVoxels;
            amplitude *= 0.5f;
            cellVoxels *= 0.5f;
        }
        for (Octave& octave : octaves_) octave.amplitude /= totalAmplitude;
        gradientPerVoxel_ /= totalAmplitude;
    }

    /// Noise (about -0.7..0.7) at every voxel centre of plane z, x fastest.
    void evaluate(int z, std::vector<float>& out) const {
        out.assign(size_t(planeDims_.x) * size_t(planeDims_.y), 0.0f);
        for (const Octave& octave : octaves_) addOctave(octave, z, out);
    }

    /// Typical change of the noise per voxel, to turn noise differences into distances.
    float gradientPerVoxel() const { return gradientPerVoxel_; }

  private:
    struct Sample {  ///< where a voxel centre lies along one axis of the lattice
        int cell;
        float offset, weight;  ///< 0..1 in the cell, and its quintic fade
    };
    struct Octave {
        float cellVoxels, amplitude, shift;
        uint32_t seed;
        std::vector<Sample> x, y;
    };
    struct Column {  ///< a lattice column's contribution at this z: gx * dx + gy * dy + c
        float gx, gy, c;
    };

    static float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

    static std::vector<Sample> axisSamples(int count, float cellVoxels, float shift) {
        std::vector<Sample> samples;
        for (int i = 0; i < count; ++i) {
            float u = (float(i) + 0.5f) / cellVoxels + shift;
            int cell = int(std::floor(u));
            samples.push_back({cell, u - float(cell), fade(u - float(cell))});
        }
        return samples;
    }

    /// One of the 12 cube-edge directions (each twice), from hash bits.
    static glm::vec3 gradient(uint32_t h) {
        glm::vec3 g(h & 1u ? 1 : -1, h & 2u ? 1 : -1, h & 4u ? 1 : -1);
        g[int((h >> 3) % 3u)] = 0.0f;
        return g;
    }

    std::vector<Column> columns(const Octave& octave, int z, int countX, int countY) const {
        float u = (float(z) + 0.5f) / octave.cellVoxels + octave.shift;
        int iz = int(std::floor(u));
        float fz = u - float(iz), wz = fade(fz);
        std::vector<Column> result;
        for (int iy = 0; iy < countY; ++iy) {
            for (int ix = 0; ix < countX; ++ix) {
                glm::vec3 g0 = gradient(hashLattice(ix, iy, iz, octave.seed));
                glm::vec3 g1 = gradient(hashLattice(ix, iy, iz + 1, octave.seed));
                result.push_back({mix(g0.x, g1.x, wz), mix(g0.y, g1.y, wz),
                                  mix(g0.z * fz, g1.z * (fz - 1.0f), wz)});
            }
        }
        return result;
    }

    void addOctave(const Octave& octave, int z, std::vector<float>& out) const {
        const int countX = octave.x.back().cell + 2, countY = octave.y.back().cell + 2;
        const std::vector<Column> cols = columns(octave, z, countX, countY);
        auto at = [](const Column& c, float dx, float dy) { return c.gx * dx + c.gy * dy + c.c; };
        float* dst = out.data();
        for (const Sample& sy : octave.y) {
            const Column* row = &cols[size_t(sy.cell) * size_t(countX)];
            for (const Sample& sx : octave.x) {
                const Column* c = row + sx.cell;
                const Column* d = c + countX;
                float fx = sx.offset, fy = sy.offset;
                float lower = mix(at(c[0], fx, fy), at(c[1], fx - 1, fy), sx.weight);
                float upper = mix(at(d[0], fx, fy - 1), at(d[1], fx - 1, fy - 1), sx.weight);
                *dst++ += octave.amplitude * mix(lower, upper, sy.weight);
            }
        }
    }

    glm::ivec2 planeDims_;
    std::vector<Octave> octaves_;
    float gradientPerVoxel_ = 0.0f;
};

struct Inclusion {
    glm::vec3 centre;  ///< voxels
    float radius;      ///< voxels
};

/// A micro-CT of a sandstone core: a cylinder along z of textured grains (140-180) separated
/// by pores (0-20), and a few dense mineral inclusions (250). Pores lie near the zero set of
/// a fractal noise, which splits space into grain-like cells; a second noise varies the pore
/// width so that grains touch in places. About 25% of the rock is pore.
class RockGenerator final : public GeneratorBase {
  public:
    explicit RockGenerator(glm::ivec3 dims)
        : GeneratorBase("rock", dims),
          cylinderRadius_(0.45f * float(std::min(dims.x, dims.y))),
          pores_({dims.x, dims.y}, minDim_ / 9.0f, 3, 0x5a17u),
          throats_({dims.x, dims.y}, minDim_ / 5.0f, 1, 0x3b0bu),
          texture_({dims.x, dims.y}, std::max(minDim_ / 40.0f, 1.5f), 2, 0x7e47u) {
        Random random(0x0c0ffeeu);
        for (int i = 0; i < 16; ++i) {
            float radius = std::max(random.uniform(0.012f, 0.035f) * minDim_, 1.0f);
            float angle = random.uniform(0.0f, 6.2831853f);
            float fromAxis = std::sqrt(random.uniform()) * (0.8f * cylinderRadius_ - radius);
            inclusions_.push_back({glm::vec3(centre_.x + fromAxis * std::cos(angle),
                                             centre_.y + fromAxis * std::sin(angle),
                                             random.uniform(0.05f, 0.95f) * float(dims.z)),
                                   radius});
        }
    }

    void fillSlab(int z0, int count, float* out) const override {
        NoisePlanes noise;  // reused across the slab's planes
        forEachPlane(z0, count, out, [&](int z, float* plane) { fillPlane(z, plane, noise); });
    }

  private:
    struct NoisePlanes {
        std::vector<float> pore, throat, texture;
    };

    void fillPlane(int z, float* plane, NoisePlanes& noise) const {
        pores_.evaluate(z, noise.pore);
        throats_.evaluate(z, noise.throat);
        texture_.evaluate(z, noise.texture);
        const std::vector<float>& texture = noise.texture;
        std::vector<const Inclusion*> nearby;
        for (const Inclusion& inclusion : inclusions_)
            if (std::abs(float(z) + 0.5f - inclusion.centre.z) < 1.5f * inclusion.radius + 1.0f)
                nearby.push_back(&inclusion);
        for (int y = 0, i = 0; y < dims_.y; ++y) {
            for (int x = 0; x < dims_.x; ++x, ++i) {
                float value = rockValue({x, y, z}, noise.pore[i], noise.throat[i], texture[i]);
                for (const Inclusion* inclusion : nearby)
                    value = std::max(value, inclusionValue(*inclusion, {x, y, z}, texture[i]));
                plane[i] = toVoxel(value);
            }
        }
    }

    /// Pore half-width in noise units: 25% of voxels fall below the pore/grain midpoint (80).
    static constexpr float kPoreHalfWidth = 0.051f;

    float rockValue(glm::ivec3 voxel, float pore, float throat, float texture) const {
        float grainValue = 160.0f + 30.0f * texture;
        float poreValue = std::clamp(8.0f + 30.0f * texture, 0.0f, 20.0f);
        // The noise's distance from the pore band, converted to voxels, sets the edge.
        float widen = std::max(1.0f + 1.6f * throat, 0.0f);
        float width = kPoreHalfWidth * widen * widen;
        float solid = coverage((width - std::abs(pore)) / pores_.gradientPerVoxel());
        float radial = glm::length(glm::vec2(fromCentre(voxel)));
        return coverage(radial - cylinderRadius_) * mix(poreValue, grainValue, solid);
    }

    static float inclusionValue(const Inclusion& inclusion, glm::ivec3 voxel, float texture) {
        float distance = glm::length(glm::vec3(voxel) + 0.5f - inclusion.centre);
        // The texture makes the inclusion lumpy rather than a perfect ball.
        return 250.0f * coverage(distance - inclusion.radius * (1.0f + 0.4f * texture));
    }

    float cylinderRadius_;
    PlaneNoise pores_, throats_, texture_;
    std::vector<Inclusion> inclusions_;
};

}  // namespace

std::unique_ptr<VolumeGenerator> makeRock(glm::ivec3 dims) {
    return std::make_unique<RockGenerator>(dims);
}

}  // namespace brickray::gen
