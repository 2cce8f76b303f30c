// What the built-in generators share: the description and slab loops of GeneratorBase, the
// one-voxel anti-aliasing, rounding to whole u8 values and portable random numbers. The
// fields themselves live in generator_shapes.cpp and generator_rock.cpp; generators.cpp names
// them and parses specs.
//
// Every generator computes one z-plane at a time from (dims, z) alone, so slabs can be made
// in any order or on any thread with identical results. Anything random (the vessel tree,
// the rock's inclusions) is drawn once in the constructor from a fixed seed with raw
// std::mt19937 outputs, whose sequence the standard fixes (std distributions are not
// portable); noise uses its own integer hash. Shapes are placed about the volume centre and
// sized by the smallest dimension, so they stay round in non-cubic volumes and scale with
// the volume; features meant to be thin have a thickness in voxels instead. Edges are
// anti-aliased over one voxel (value * clamp(0.5 - signedDistanceVoxels, 0, 1)), so trilinear
// rendering looks clean, and values are rounded to whole numbers in [0, 255] (exact in u8).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <string_view>

#include <brickray/bricking/generators.h>
#include <brickray/core/error.h>

namespace brickray::gen {

/// Fraction of a voxel inside a solid whose signed distance (voxels, negative inside) at the
/// voxel centre is `distance`: a one-voxel ramp, enough for clean trilinear edges.
inline float coverage(float distance) {
    return std::clamp(0.5f - distance, 0.0f, 1.0f);
}

/// Whole numbers in the u8 range, so that u8 storage holds exactly what was computed.
inline float toVoxel(float value) {
    return std::round(std::clamp(value, 0.0f, 255.0f));
}

/// a + (b - a) * t; std::lerp's exactness guarantees cost branches in the inner loops.
inline float mix(float a, float b, float t) {
    return a + (b - a) * t;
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

// ---- the fields (dims >= 1, checked by makeGenerator) --------------------------------------

std::unique_ptr<VolumeGenerator> makeSphere(glm::ivec3 dims);
std::unique_ptr<VolumeGenerator> makeRamp(glm::ivec3 dims);
std::unique_ptr<VolumeGenerator> makeShell(glm::ivec3 dims);
std::unique_ptr<VolumeGenerator> makeVessels(glm::ivec3 dims);
std::unique_ptr<VolumeGenerator> makeRock(glm::ivec3 dims);

}  // namespace brickray::gen
