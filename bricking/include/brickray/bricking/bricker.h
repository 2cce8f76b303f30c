/// @file bricker.h
/// Bricks in memory: the payload of every brick (interior plus apron, in the volume's storage
/// type) and its kind. The on-disk format and slab-wise bricking come with the bricking tool;
/// this is what both produce and what residency uploads.
#pragma once

#include <cstdint>
#include <vector>

#include <brickray/bricking/brick_layout.h>
#include <brickray/core/volume.h>

namespace brickray {

/// What a brick holds.
enum class BrickKind : uint8_t {
    /// no active voxel in a sparse source (OpenVDB): every voxel holds `constant` (the background,
    /// or a level set's -background inside), drawn like a Constant brick; no payload
    Empty,
    Constant,  ///< every voxel of interior and apron has one value: stored as that value
    Data,      ///< a payload of storedEdge()^3 voxels
};

/// One brick.
struct Brick {
    BrickKind kind = BrickKind::Empty;
    float constant = 0.0f;         ///< the value of a Constant or Empty brick, in data units
    std::vector<uint8_t> payload;  ///< Data: storedEdge()^3 voxels, x fastest, storage type
};

/// A volume cut into bricks.
struct BrickedVolume {
    VolumeDesc desc;
    BrickLayout layout;
    std::vector<Brick> bricks;  ///< by BrickLayout::brickIndex
};

/// Cuts a dense volume into bricks with aprons; bricks whose stored voxels are all one value
/// (NaN compared by bits) become Constant. Throws InputError for a bad layout.
BrickedVolume brickVolume(const DenseVolume& volume, int brickSize = 32, int apron = 1);

/// Writes `count` values in data units as the storage type's bytes (values are rounded and
/// clamped to the type's range for integer types).
void encodeVoxels(VoxelType type, const float* values, size_t count, uint8_t* out);
/// Reads voxel `index` of a payload in data units.
float decodeVoxel(VoxelType type, const uint8_t* payload, size_t index);
/// Reads the first `count` voxels of a payload (or any bytes of the storage type) in data units.
void decodeVoxels(VoxelType type, const uint8_t* payload, size_t count, float* out);

}  // namespace brickray
