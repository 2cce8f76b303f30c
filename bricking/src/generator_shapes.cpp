/// @file generator_shapes.cpp
/// The generators made of shapes with a signed distance: the analytic sphere and ramp of the
/// tests, the shell (large smooth surfaces, holes and very thin features) and the vessel tree
/// (a sparse tree of tapered capsules).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "generator_fields.h"

namespace brickray::gen {
namespace {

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

}  // namespace

std::unique_ptr<VolumeGenerator> makeSphere(glm::ivec3 dims) {
    return std::make_unique<SphereGenerator>(dims);
}

std::unique_ptr<VolumeGenerator> makeRamp(glm::ivec3 dims) {
    return std::make_unique<RampGenerator>(dims);
}

std::unique_ptr<VolumeGenerator> makeShell(glm::ivec3 dims) {
    return std::make_unique<ShellGenerator>(dims);
}

std::unique_ptr<VolumeGenerator> makeVessels(glm::ivec3 dims) {
    return std::make_unique<VesselGenerator>(dims);
}

}  // namespace brickray::gen
