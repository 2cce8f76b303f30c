/// @file volume.h
/// The description of a scalar volume and a dense in-memory volume.
///
/// Coordinates: a volume of dims (X,Y,Z) occupies the box [0, dims] in "box coordinates"
/// (units of voxels); voxel (i,j,k) has its centre at (i+0.5, j+0.5, k+0.5). World coordinates
/// are box coordinates times the spacing, turned by the direction matrix, plus the origin:
/// world = origin + direction * (spacing * box). Every stage uses this convention; the
/// renderers work in box coordinates and take the camera there (toBox, toBoxAxes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

namespace brickray {

/// Storage type of voxel values.
enum class VoxelType : uint8_t { U8, U16, I16, F32 };

/// Bytes per voxel of a type.
size_t voxelTypeSize(VoxelType type);
/// "u8", "u16", "i16", "f32".
std::string_view voxelTypeName(VoxelType type);
/// Parses a type name; throws InputError on an unknown name.
VoxelType parseVoxelType(std::string_view name);

/// What every stage knows about a volume without touching its voxels.
struct VolumeDesc {
    glm::ivec3 dims{0};       ///< voxels per axis, each >= 1
    glm::dvec3 spacing{1.0};  ///< world size of a voxel per axis
    glm::dvec3 origin{0.0};   ///< world position of the box corner (0,0,0)
    /// The world directions of the index axes x, y, z (its columns, orthonormal; a reflection,
    /// determinant -1, is allowed): NRRD space directions, NIfTI sform/qform, MetaImage
    /// TransformMatrix, an OpenVDB rotation. Identity for axis-aligned volumes.
    glm::dmat3 direction{1.0};
    VoxelType type = VoxelType::U8;
    double valueMin = 0.0;  ///< smallest voxel value (NaN voxels excluded)
    double valueMax = 0.0;  ///< largest voxel value
    std::string source;     ///< human-readable description of where it came from

    size_t voxelCount() const { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z); }
    /// World extent of the box, along its own axes.
    glm::dvec3 extent() const { return glm::dvec3(dims) * spacing; }
    /// True when the direction is exactly the identity (then no stage rotates anything).
    bool axisAligned() const { return direction == glm::dmat3(1.0); }
    /// World position of the box centre.
    glm::dvec3 center() const { return origin + toWorldAxes(0.5 * extent()); }
    /// A world vector along the box's axes (the inverse direction), and back.
    glm::dvec3 toBoxAxes(glm::dvec3 world) const {
        return axisAligned() ? world : glm::transpose(direction) * world;
    }
    glm::dvec3 toWorldAxes(glm::dvec3 box) const { return axisAligned() ? box : direction * box; }
    /// Box coordinates (voxels) of a world point.
    glm::dvec3 toBox(glm::dvec3 world) const { return toBoxAxes(world - origin) / spacing; }
};

/// A whole volume in memory, values held as floats in data units (exact for u8, u16, i16).
/// Used by the generators, the in-memory bricker and the CPU reference renderer.
class DenseVolume {
  public:
    DenseVolume() = default;
    /// Allocates dims voxels of the given type, all zero.
    DenseVolume(glm::ivec3 dims, VoxelType type);

    const VolumeDesc& desc() const { return desc_; }
    VolumeDesc& desc() { return desc_; }
    glm::ivec3 dims() const { return desc_.dims; }

    size_t index(int x, int y, int z) const {
        return (size_t(z) * size_t(desc_.dims.y) + size_t(y)) * size_t(desc_.dims.x) + size_t(x);
    }
    float at(int x, int y, int z) const { return values_[index(x, y, z)]; }
    float& at(int x, int y, int z) { return values_[index(x, y, z)]; }
    /// Value with coordinates clamped to the volume (clamp-to-edge).
    float clampedAt(glm::ivec3 p) const;

    std::vector<float>& values() { return values_; }
    const std::vector<float>& values() const { return values_; }

    /// Recomputes desc().valueMin/valueMax from the voxels (NaN ignored).
    void updateValueRange();

  private:
    VolumeDesc desc_;
    std::vector<float> values_;
};

}  // namespace brickray
