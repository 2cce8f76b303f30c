/// @file brick_layout.h
/// How a volume is cut into bricks: interiors of B^3 voxels on a regular grid, each stored with
/// an apron of A voxels per side that holds the neighbours' real voxels (clamped at the volume
/// border), so that trilinear filtering inside a brick never reads across its edge.
#pragma once

#include <cstddef>

#include <glm/glm.hpp>

namespace brickray {

/// The brick grid of a volume.
struct BrickLayout {
    glm::ivec3 volumeDims{1};
    int brickSize = 32;  ///< B: interior voxels per axis
    int apron = 1;       ///< A: apron voxels on each side

    /// Throws InputError unless dims >= 1, B >= 1 and 0 <= A <= B.
    BrickLayout(glm::ivec3 dims, int brickSize, int apron);
    BrickLayout() = default;

    /// Bricks per axis: ceil(dims / B). Dims need not be multiples of B.
    glm::ivec3 gridDims() const { return (volumeDims + brickSize - 1) / brickSize; }
    size_t brickCount() const;
    /// Voxels per axis of a stored brick: B + 2A.
    int storedEdge() const { return brickSize + 2 * apron; }
    size_t storedVoxels() const {
        return size_t(storedEdge()) * size_t(storedEdge()) * size_t(storedEdge());
    }
    /// Linear index of brick b, x fastest.
    size_t brickIndex(glm::ivec3 b) const;
    glm::ivec3 brickCoord(size_t index) const;
    /// First interior voxel of brick b (its apron starts A voxels before).
    glm::ivec3 brickOrigin(glm::ivec3 b) const { return b * brickSize; }
    /// The volume voxel that stored voxel (0,0,0) of brick b repeats: brickOrigin(b) - A. It
    /// lies outside the volume for border bricks, whose stored voxels are clamped to it.
    glm::ivec3 storedOrigin(glm::ivec3 b) const { return brickOrigin(b) - apron; }
    /// Interior voxels of brick b per axis: B, fewer where the volume ends inside the brick.
    glm::ivec3 interiorSize(glm::ivec3 b) const {
        return glm::min(glm::ivec3(brickSize), volumeDims - brickOrigin(b));
    }
    /// Index in a stored brick (x fastest) of stored voxel s, 0 <= s < storedEdge().
    size_t storedIndex(glm::ivec3 s) const {
        size_t edge = size_t(storedEdge());
        return (size_t(s.z) * edge + size_t(s.y)) * edge + size_t(s.x);
    }
    /// Index in a stored brick of interior voxel v (counted from the brick's first interior
    /// voxel): the apron comes first on every axis, so it is storedIndex(v + A).
    size_t interiorIndex(glm::ivec3 v) const { return storedIndex(v + apron); }
    /// The stored voxel at index i of a stored brick (the inverse of storedIndex).
    glm::ivec3 storedCoord(size_t i) const;
    /// The brick whose interior holds box coordinate u (clamped to the grid): floor(u / B).
    glm::ivec3 brickOfPoint(glm::dvec3 u) const;
};

}  // namespace brickray
