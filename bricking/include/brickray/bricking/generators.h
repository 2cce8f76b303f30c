/// @file generators.h
/// Procedural volumes: sparse structures of any size, computed slab by slab so that a volume
/// larger than memory can be produced in bounded memory. They are the embedded default
/// dataset of the demo and the test volumes of every stage.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <brickray/core/volume.h>

namespace brickray {

/// A procedural volume. fillSlab() is a pure function of (name, dims, z): any slab may be
/// computed in any order, on any thread, with the same result.
class VolumeGenerator {
  public:
    virtual ~VolumeGenerator() = default;
    /// dims, spacing, type and value range (the range is the generator's nominal one).
    virtual VolumeDesc desc() const = 0;
    /// Writes voxels with z in [z0, z0 + count), x fastest then y, in data units.
    virtual void fillSlab(int z0, int count, float* out) const = 0;
};

/// Names of the built-in generators ("shell", "rock", "vessels", ...).
std::vector<std::string> generatorNames();

/// Makes a generator by name; throws InputError for an unknown name or dims < 1.
std::unique_ptr<VolumeGenerator> makeGenerator(std::string_view name, glm::ivec3 dims);

/// Parses "gen:NAME[:SIZE]" where SIZE is N (a cube) or XxYxZ; default size 256.
/// Throws InputError naming the problem.
std::unique_ptr<VolumeGenerator> makeGeneratorFromSpec(std::string_view spec);

/// Computes the whole volume in memory.
DenseVolume generateDense(const VolumeGenerator& generator);

}  // namespace brickray
