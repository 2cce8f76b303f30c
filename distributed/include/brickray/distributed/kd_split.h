/// @file kd_split.h
/// The k-d split of a volume's level-0 brick grid into parts, one per process of a distributed
/// frame: planes at brick boundaries, each chosen so that the occupied (Data) bricks divide in
/// proportion to the processes on either side; and the order in which the parts lie front to
/// back for an eye.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include <brickray/raycast/render_settings.h>

namespace brickray {

class BrkFile;

/// A k-d tree whose leaves are the parts 0 .. parts-1.
struct KdTree {
    struct Node {
        int axis = -1;             ///< the split's axis; -1 for a leaf
        int split = 0;             ///< the split plane, in bricks (low child below it)
        int low = -1, high = -1;   ///< child nodes
        int part = -1;             ///< a leaf's part
        int first = 0, count = 0;  ///< the node's parts: first .. first + count - 1
        glm::ivec3 lo{0}, hi{0};   ///< the node's bricks, [lo, hi)
    };
    std::vector<Node> nodes;  ///< nodes[0] is the root
    int parts = 0;
    int brickSize = 0;  ///< level-0 voxels per brick edge
    glm::ivec3 grid{0};
};

/// Splits a grid of bricks (`weights`: one per brick, x fastest) into `parts` boxes: a node of
/// n parts gives n/2 to its low child and the rest to its high one, cut across its longest axis
/// at the brick plane whose weight below comes nearest to that share (the geometric share when
/// the node weighs nothing). With more parts than bricks along the way some parts are empty.
/// Throws InputError for parts < 1 or weights of the wrong size.
KdTree splitBrickGrid(glm::ivec3 grid, int brickSize, std::span<const uint64_t> weights, int parts);

/// splitBrickGrid over level 0 of `file`, each Data brick weighing 1.
KdTree splitBrkFile(const BrkFile& file, int parts);

/// The part's box as RenderSettings::part takes it: [lo, hi) in box coordinates (voxels),
/// infinite on the volume's outer faces, so that the parts tile space. No resume frame.
RenderPart partBox(const KdTree& tree, int part);

/// The parts front to back as seen from `eyeBox` (box coordinates): at every node the child on
/// the eye's side first. Every ray meets the parts it crosses in this order.
std::vector<int> visibilityOrder(const KdTree& tree, glm::dvec3 eyeBox);

}  // namespace brickray
