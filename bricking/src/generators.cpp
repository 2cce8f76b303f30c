/// @file generators.cpp
/// The built-in procedural volumes.
///
/// Every generator computes one z-plane at a time from (dims, z) alone, so slabs can be made
/// in any order or on any thread with identical results. Anything random (the vessel tree,
/// the rock's inclusions) is drawn once in the constructor from a fixed seed with raw
/// std::mt19937 outputs, whose sequence the standard fixes (std distributions are not
/// portable); noise uses its own integer hash. Shapes are placed about the volume centre and
/// sized by the smallest dimension, so they stay round in non-cubic volumes and scale with
/// the volume; features meant to be thin have a thickness in voxels instead. Edges are
/// anti-aliased over one voxel (value * clamp(0.5 - signedDistanceVoxels, 0, 1)), so trilinear
/// rendering looks clean, and values are rounded to whole numbers in [0, 255] (exact in u8).
#include <brickray/bricking/generators.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <random>

#include <brickray/core/error.h>

namespace brickray {
namespace {

constexpr std::array<std::string_view, 5> kGeneratorNames = {"shell", "rock", "vessels", "sphere",
                                                             "ramp"};
constexpr int kMaxAxisVoxels = 65536;

/// Fraction of a voxel inside a solid whose signed distance (voxels, negative inside) at the
/// voxel centre is `distance`: a one-voxel ramp, enough for clean trilinear edges.
float coverage(float distance) {
    return std::clamp(0.5f - distance, 0.0f, 1.0f);
}

/// Whole numbers in the u8 range, so that u8 storage holds exactly what was computed.
float toVoxel(float value) {
    return std::round(std::clamp(value, 0.0f, 255.0f));
}

/// a + (b - a) * t; std::lerp's exactness guarantees cost branches in the inner loops.
float mix(float a, float b, float t) {
    return a + (b - a) * t;
}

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

/// Uniform floats from raw mt19937 outputs (portable, unlike std distributions).
class Random {
  public:
    explicit Random(uint32_t seed) : engine_(seed) {}
    float uniform() { return float(uint32_t(engine_()) >> 8) * (1.0f / 16777216.0f); }
    float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
    glm::vec3 unitVector() {
        for (;;) {  // rejection sampling keeps the direction isotropic
            glm::vec3 v{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};  // braces: in order
            float lengthSquared = glm::dot(v, v);
            if (lengthSquared > 1e-4f && lengthSquared <= 1.0f) return v / std::sqrt(lengthSquared);
        }
    }

  private:
    std::mt19937 engine_;
};

/// Common part of every generator: the description and the slab loops.
class GeneratorBase : public VolumeGenerator {
  public:
    GeneratorBase(std::string_view name, glm::ivec3 dims)
        : dims_(dims),
          minDim_(float(std::min({dims.x, dims.y, dims.z}))),
          centre_(glm::vec3(dims) * 0.5f),
          name_(name) {}

    VolumeDesc desc() const override {
        VolumeDesc d;
        d.dims = dims_;
        d.type = VoxelType::U8;
        d.valueMin = 0.0;
        d.valueMax = 255.0;
        d.source = "gen:" + name_ + ":" + std::to_string(dims_.x) + "x" + std::to_string(dims_.y) +
                   "x" + std::to_string(dims_.z);
        return d;
    }

  protected:
    size_t planeVoxels() const { return size_t(dims_.x) * size_t(dims_.y); }
    /// Voxel centre relative to the volume centre, in voxels.
    glm::vec3 fromCentre(glm::ivec3 voxel) const { return glm::vec3(voxel) + 0.5f - centre_; }

    /// Calls fillPlane(z, plane) for each plane of the slab; a plane must depend on z alone.
    template <typename FillPlane>
    void forEachPlane(int z0, int count, float* out, FillPlane&& fillPlane) const {
        BR_CHECK_GE(z0, 0);
        BR_CHECK_GE(count, 0);
        BR_CHECK_LE(z0 + count, dims_.z);
        for (int i = 0; i < count; ++i) fillPlane(z0 + i, out + size_t(i) * planeVoxels());
    }

    /// Fills the slab with toVoxel(valueAt(voxel)), for generators given by a formula.
    template <typename ValueAt>
    void fillVoxels(int z0, int count, float* out, ValueAt&& valueAt) const {
        forEachPlane(z0, count, out, [&](int z, float* plane) {
            for (int y = 0; y < dims_.y; ++y)
                for (int x = 0; x < dims_.x; ++x) *plane++ = toVoxel(valueAt(glm::ivec3(x, y, z)));
        });
    }

    glm::ivec3 dims_;
    float minDim_;  ///< sizes are fractions of this, so shapes stay round
    glm::vec3 centre_;

  private:
    std::string name_;
};

// ---- sphere and ramp: analytic test volumes -----------------------------------------------

/// A solid ball of value 200, radius 0.35 of the smallest dimension, centred.
class SphereGenerator final : public GeneratorBase {
  public:
    explicit SphereGenerator(glm::ivec3 dims) : GeneratorBase("sphere", dims) {}

    void fillSlab(int z0, int count, float* out) const override {
        fillVoxels(z0, count, out, [this](glm::ivec3 voxel) {
            return 200.0f * coverage(glm::length(fromCentre(voxel)) - 0.35f * minDim_);
        });
    }
};

/// value(x, y, z) = min(x, 255): whole numbers, linear in x, so trilinear interpolation at box
/// coordinate u reproduces u - 0.5 exactly (between voxel centres, below the clamp).
class RampGenerator final : public GeneratorBase {
  public:
    explicit RampGenerator(glm::ivec3 dims) : GeneratorBase("ramp", dims) {}

    void fillSlab(int z0, int count, float* out) const override {
        fillVoxels(z0, count, out, [](glm::ivec3 voxel) { return float(std::min(voxel.x, 255)); });
    }
};

// ---- shell: large smooth surfaces, holes and very thin features ---------------------------

struct Torus {
    glm::vec3 normal;
    float majorRadius;
};

float torusDistance(glm::vec3 p, const Torus& torus, float tubeRadius) {
    float height = glm::dot(p, torus.normal);
    float radial = glm::length(p - height * torus.normal);
    return glm::length(glm::vec2(radial - torus.majorRadius, height)) - tubeRadius;
}

/// A flat ring (washer) in the plane through the origin with the given normal.
float washerDistance(glm::vec3 p, glm::vec3 normal, glm::vec2 radii, float halfThickness) {
    float height = glm::dot(p, normal);
    float radial = glm::length(p - height * normal);
    glm::vec2 q(std::max(radii.x - radial, radial - radii.y), std::abs(height) - halfThickness);
    return glm::length(glm::max(q, 0.0f)) + std::min(std::max(q.x, q.y), 0.0f);
}

/// A spherical shell (200) with round holes, a dense core (120), and three rings around it
/// plus a ring and a washer inside (255), 2 voxels thick up to a 512 volume.
class ShellGenerator final : public GeneratorBase {
  public:
    explicit ShellGenerator(glm::ivec3 dims) : GeneratorBase("shell", dims) {
        const float s = minDim_;
        thickness_ = std::max(0.04f * s, 1.5f);
        midRadius_ = 0.42f * s - 0.5f * thickness_;
        thinHalfThickness_ = std::max(1.0f, 0.002f * s);
        reachRadius_ = 0.465f * s + thinHalfThickness_ + 1.0f;
        rings_ = {Torus{{0, 0, 1}, 0.465f * s},
                  Torus{glm::normalize(glm::vec3(1, 0, 1)), 0.455f * s},
                  Torus{glm::normalize(glm::vec3(-1, 1, 0.3f)), 0.445f * s},
                  Torus{glm::normalize(glm::vec3(0, 1, 0.2f)), 0.3f * s}};
        holeDirections_ = {glm::vec3(1, 0.2f, 0.1f), glm::vec3(-0.4f, 1, 0.3f),
                           glm::vec3(-0.5f, -0.6f, 0.7f), glm::vec3(0.2f, -0.3f, -1),
                           glm::vec3(-1, 0.1f, -0.2f)};
        for (glm::vec3& direction : holeDirections_) direction = glm::normalize(direction);
    }

    void fillSlab(int z0, int count, float* out) const override {
        fillVoxels(z0, count, out, [this](glm::ivec3 voxel) { return valueAt(fromCentre(voxel)); });
    }

  private:
    float valueAt(glm::vec3 p) const {
        float r = glm::length(p);
        if (r > reachRadius_) return 0.0f;  // the corners hold nothing: skip the features
        float shell = 200.0f * coverage(shellDistance(p, r));
        float core = 120.0f * coverage(r - 0.1f * minDim_);
        float thin = 255.0f * coverage(thinDistance(p));
        return std::max({shell, core, thin});
    }

    float shellDistance(glm::vec3 p, float r) const {
        float distance = std::abs(r - midRadius_) - 0.5f * thickness_;
        for (glm::vec3 direction : holeDirections_) {
            float along = glm::dot(p, direction);
            if (along <= 0.0f) continue;  // each hole goes through one side only
            distance = std::max(distance, 0.07f * minDim_ - glm::length(p - along * direction));
        }
        return distance;
    }

    float thinDistance(glm::vec3 p) const {
        glm::vec3 washerNormal = glm::normalize(glm::vec3(0.3f, -0.2f, 1));
        float distance =
            washerDistance(p, washerNormal, glm::vec2(0.15f, 0.26f) * minDim_, thinHalfThickness_);
        for (const Torus& ring : rings_)
            distance = std::min(distance, torusDistance(p, ring, thinHalfThickness_));
        return distance;
    }

    float thickness_, midRadius_, thinHalfThickness_, reachRadius_;
    std::array<Torus, 4> rings_;
    std::array<glm::vec3, 5> holeDirections_;
};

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

// ---- vessels: a sparse tree of tapered capsules -------------------------------------------

struct Capsule {
    glm::vec3 a, b;          ///< end points, voxels
    float radiusA, radiusB;  ///< radii at a and b, voxels
    glm::ivec3 lo, hi;       ///< inclusive voxel bounds of the voxels it touches
};

float capsuleDistance(glm::vec3 p, const Capsule& capsule) {
    glm::vec3 axis = capsule.b - capsule.a;
    float t = glm::dot(p - capsule.a, axis) / std::max(glm::dot(axis, axis), 1e-12f);
    t = std::clamp(t, 0.0f, 1.0f);
    return glm::length(p - (capsule.a + t * axis)) - mix(capsule.radiusA, capsule.radiusB, t);
}

/// A CT angiogram: a random binary tree (fixed seed) of curved, tapering vessels (220) grown
/// from a root near the z = 0 face. Each branch feeds a region of the box and steers to a
/// point in its middle; its two children split the region across a long axis. So the tree
/// fills any box evenly, as vessels feed an organ. Positions are box-normalised (the tree
/// fills non-cubic boxes); radii start at 3% of the smallest dimension, at least 0.7 voxel.
class VesselGenerator final : public GeneratorBase {
  public:
    explicit VesselGenerator(glm::ivec3 dims) : GeneratorBase("vessels", dims) {
        Random random(0xa4913u);
        grow(random, {glm::vec3(0.5f, 0.45f, 0.02f), glm::vec3(0, 0, 1), glm::vec3(0), glm::vec3(1),
                      0.03f * minDim_, 0});
    }

    void fillSlab(int z0, int count, float* out) const override {
        forEachPlane(z0, count, out, [this](int z, float* plane) {
            std::fill(plane, plane + planeVoxels(), 0.0f);
            for (const Capsule& capsule : capsules_)
                if (z >= capsule.lo.z && z <= capsule.hi.z) rasterise(capsule, z, plane);
        });
    }

  private:
    struct Branch {
        glm::vec3 start, direction;    ///< box-normalised
        glm::vec3 regionLo, regionHi;  ///< the part of the box this subtree feeds
        float radius;                  ///< voxels, at the start
        int level;
    };
    static constexpr int kLevels = 9;
    static constexpr int kSegmentsPerBranch = 4;
    static constexpr float kTaper = 0.79f;           // Murray's law for an even split: 2^(-1/3)
    static constexpr float kThinnestRadius = 0.45f;  ///< voxels, drawn at least 0.7

    void grow(Random& random, const Branch& branch) {
        glm::vec3 direction = branch.direction;
        const glm::vec3 end = growBranch(random, branch, direction);
        if (branch.level + 1 >= kLevels) return;
        glm::vec3 size = branch.regionHi - branch.regionLo;
        int axis = int(random.uniform() * 3.0f);
        while (size[axis] < 0.7f * std::max({size.x, size.y, size.z})) axis = (axis + 1) % 3;
        glm::vec3 firstHi = branch.regionHi, secondLo = branch.regionLo;
        firstHi[axis] = secondLo[axis] =
            branch.regionLo[axis] + size[axis] * random.uniform(0.35f, 0.65f);
        const float radius = branch.radius * kTaper;
        grow(random, {end, direction, branch.regionLo, firstHi, radius, branch.level + 1});
        grow(random, {end, direction, secondLo, branch.regionHi, radius, branch.level + 1});
    }

    /// Adds the branch's wiggly, tapering segments towards a random point in the middle of
    /// its region; returns the end point and leaves the end direction in `direction`.
    glm::vec3 growBranch(Random& random, const Branch& branch, glm::vec3& direction) {
        // Braces: their elements are evaluated in order, a constructor call's arguments are not.
        glm::vec3 pick{random.uniform(), random.uniform(), random.uniform()};
        glm::vec3 target = glm::mix(branch.regionLo, branch.regionHi, 0.25f + 0.5f * pick);
        float step = glm::length(target - branch.start) * random.uniform(0.6f, 0.9f) /
                     float(kSegmentsPerBranch);
        glm::vec3 p = branch.start;
        for (int i = 0; i < kSegmentsPerBranch; ++i) {
            glm::vec3 toTarget = target - p;
            if (glm::dot(toTarget, toTarget) > 1e-8f) toTarget = glm::normalize(toTarget);
            direction = glm::normalize(direction + toTarget + 0.5f * random.unitVector());
            glm::vec3 next = glm::clamp(p + direction * step, 0.03f, 0.97f);
            float t0 = float(i) / kSegmentsPerBranch, t1 = float(i + 1) / kSegmentsPerBranch;
            // Vessels much thinner than a voxel would not show in a scan of this size; the
            // tree is still grown, so that its shape does not depend on the size.
            if (branch.radius >= kThinnestRadius)
                addCapsule(p, next, branch.radius * mix(1.0f, kTaper, t0),
                           branch.radius * mix(1.0f, kTaper, t1));
            p = next;
        }
        return p;
    }

    void addCapsule(glm::vec3 a, glm::vec3 b, float radiusA, float radiusB) {
        Capsule capsule{a * glm::vec3(dims_),
                        b * glm::vec3(dims_),
                        std::max(radiusA, 0.7f),
                        std::max(radiusB, 0.7f),
                        {},
                        {}};
        float reach = std::max(capsule.radiusA, capsule.radiusB) + 1.0f;
        capsule.lo = glm::max(glm::ivec3(glm::floor(glm::min(capsule.a, capsule.b) - reach)), 0);
        capsule.hi =
            glm::min(glm::ivec3(glm::ceil(glm::max(capsule.a, capsule.b) + reach)), dims_ - 1);
        capsules_.push_back(capsule);
    }

    void rasterise(const Capsule& capsule, int z, float* plane) const {
        for (int y = capsule.lo.y; y <= capsule.hi.y; ++y) {
            float* row = plane + size_t(y) * size_t(dims_.x);
            for (int x = capsule.lo.x; x <= capsule.hi.x; ++x) {
                float distance = capsuleDistance(glm::vec3(x, y, z) + 0.5f, capsule);
                row[x] = std::max(row[x], toVoxel(220.0f * coverage(distance)));
            }
        }
    }

    std::vector<Capsule> capsules_;
};

// ---- names and specs ----------------------------------------------------------------------

std::string namesList() {
    std::string list;
    for (std::string_view name : kGeneratorNames)
        list += (list.empty() ? "" : ", ") + std::string(name);
    return list;
}

bool isGeneratorName(std::string_view name) {
    return std::find(kGeneratorNames.begin(), kGeneratorNames.end(), name) != kGeneratorNames.end();
}

[[noreturn]] void throwSpecError(std::string_view spec, const std::string& problem) {
    throw InputError("generator spec '" + std::string(spec) + "': " + problem +
                     " (expected gen:NAME[:SIZE] with SIZE N or XxYxZ and NAME one of " +
                     namesList() + ")");
}

int parseAxisSize(std::string_view text, std::string_view spec) {
    const std::string quoted = "size '" + std::string(text) + "'";
    if (text.empty() || text.find_first_not_of("0123456789") != std::string_view::npos)
        throwSpecError(spec, quoted + " is not a positive integer");
    long long value = 0;
    auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error == std::errc::result_out_of_range || value > kMaxAxisVoxels)
        throwSpecError(spec, quoted + " is more than " + std::to_string(kMaxAxisVoxels));
    if (value == 0) throwSpecError(spec, quoted + " must be at least 1");
    return int(value);
}

glm::ivec3 parseSize(std::string_view text, std::string_view spec) {
    std::vector<int> axes;
    for (size_t start = 0, cross = 0; cross != std::string_view::npos; start = cross + 1) {
        cross = text.find('x', start);
        axes.push_back(parseAxisSize(text.substr(start, cross - start), spec));
    }
    if (axes.size() == 1) return glm::ivec3(axes[0]);
    if (axes.size() != 3)
        throwSpecError(spec, "size '" + std::string(text) + "' is not N or XxYxZ");
    return {axes[0], axes[1], axes[2]};
}

}  // namespace

std::vector<std::string> generatorNames() {
    return {kGeneratorNames.begin(), kGeneratorNames.end()};
}

std::unique_ptr<VolumeGenerator> makeGenerator(std::string_view name, glm::ivec3 dims) {
    if (!isGeneratorName(name))
        throw InputError("unknown generator '" + std::string(name) + "' (expected one of " +
                         namesList() + ")");
    if (dims.x < 1 || dims.y < 1 || dims.z < 1)
        throw InputError("generator '" + std::string(name) + "' needs at least 1 voxel per axis");
    if (name == "shell") return std::make_unique<ShellGenerator>(dims);
    if (name == "rock") return std::make_unique<RockGenerator>(dims);
    if (name == "vessels") return std::make_unique<VesselGenerator>(dims);
    if (name == "sphere") return std::make_unique<SphereGenerator>(dims);
    return std::make_unique<RampGenerator>(dims);
}

std::unique_ptr<VolumeGenerator> makeGeneratorFromSpec(std::string_view spec) {
    constexpr std::string_view kPrefix = "gen:";
    if (!spec.starts_with(kPrefix)) throwSpecError(spec, "missing 'gen:' prefix");
    std::string_view rest = spec.substr(kPrefix.size());
    size_t colon = rest.find(':');
    std::string_view name = rest.substr(0, colon);
    if (!isGeneratorName(name))
        throwSpecError(spec, "unknown generator '" + std::string(name) + "'");
    glm::ivec3 dims(256);
    if (colon != std::string_view::npos) dims = parseSize(rest.substr(colon + 1), spec);
    return makeGenerator(name, dims);
}

DenseVolume generateDense(const VolumeGenerator& generator) {
    const VolumeDesc desc = generator.desc();
    DenseVolume volume(desc.dims, desc.type);
    volume.desc() = desc;  // keeps the nominal value range, not the voxels' actual one
    constexpr int kSlabPlanes = 16;
    for (int z0 = 0; z0 < desc.dims.z; z0 += kSlabPlanes) {
        int count = std::min(kSlabPlanes, desc.dims.z - z0);
        generator.fillSlab(z0, count, volume.values().data() + volume.index(0, 0, z0));
    }
    return volume;
}

}  // namespace brickray
