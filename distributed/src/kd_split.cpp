#include <brickray/distributed/kd_split.h>

#include <cmath>
#include <limits>

#include <brickray/bricking/bricker.h>
#include <brickray/bricking/brk_file.h>
#include <brickray/core/error.h>

namespace brickray {
namespace {

struct Splitter {
    glm::ivec3 grid;
    std::span<const uint64_t> weights;
    KdTree& tree;

    uint64_t weight(glm::ivec3 b) const {
        return weights[(size_t(b.z) * size_t(grid.y) + size_t(b.y)) * size_t(grid.x) + size_t(b.x)];
    }

    /// Weight of each slab of the box [lo, hi) across `axis`.
    std::vector<uint64_t> slabWeights(glm::ivec3 lo, glm::ivec3 hi, int axis) const {
        std::vector<uint64_t> slabs(size_t(hi[axis] - lo[axis]), 0);
        for (int z = lo.z; z < hi.z; ++z)
            for (int y = lo.y; y < hi.y; ++y)
                for (int x = lo.x; x < hi.x; ++x) {
                    glm::ivec3 b(x, y, z);
                    slabs[size_t(b[axis] - lo[axis])] += weight(b);
                }
        return slabs;
    }

    int build(glm::ivec3 lo, glm::ivec3 hi, int parts, int firstPart) {
        int index = int(tree.nodes.size());
        tree.nodes.push_back({});
        tree.nodes[size_t(index)].lo = lo, tree.nodes[size_t(index)].hi = hi;
        tree.nodes[size_t(index)].first = firstPart, tree.nodes[size_t(index)].count = parts;
        if (parts == 1) {
            tree.nodes[size_t(index)].part = firstPart;
            return index;
        }
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
        const int lowParts = parts / 2, extent = hi[axis] - lo[axis];
        // The plane whose weight below is nearest the low child's share; among equals, the one
        // nearest the geometric share. An axis one brick (or none) long leaves one side empty.
        int split = lo[axis] + (extent * lowParts + parts / 2) / parts;
        if (extent >= 2) {
            std::vector<uint64_t> slabs = slabWeights(lo, hi, axis);
            uint64_t total = 0;
            for (uint64_t w : slabs) total += w;
            if (total > 0) {
                const double share = double(total) * double(lowParts) / double(parts);
                const double geometric = double(extent) * double(lowParts) / double(parts);
                double best = std::numeric_limits<double>::infinity(), bestTie = best;
                uint64_t below = 0;
                for (int s = 1; s < extent; ++s) {
                    below += slabs[size_t(s - 1)];
                    double miss = std::abs(double(below) - share);
                    double tie = std::abs(double(s) - geometric);
                    if (miss < best || (miss == best && tie < bestTie))
                        best = miss, bestTie = tie, split = lo[axis] + s;
                }
            }
        }
        glm::ivec3 lowHi = hi, highLo = lo;
        lowHi[axis] = split, highLo[axis] = split;
        int low = build(lo, lowHi, lowParts, firstPart);
        int high = build(highLo, hi, parts - lowParts, firstPart + lowParts);
        KdTree::Node& node = tree.nodes[size_t(index)];
        node.axis = axis, node.split = split, node.low = low, node.high = high;
        return index;
    }
};

}  // namespace

KdTree splitBrickGrid(glm::ivec3 grid, int brickSize, std::span<const uint64_t> weights,
                      int parts) {
    if (parts < 1) throw InputError("a k-d split needs at least one part");
    if (glm::any(glm::lessThan(grid, glm::ivec3(1))) || brickSize < 1 ||
        weights.size() != size_t(grid.x) * size_t(grid.y) * size_t(grid.z))
        throw InputError("a k-d split needs one weight per brick of a non-empty grid");
    KdTree tree;
    tree.parts = parts, tree.brickSize = brickSize, tree.grid = grid;
    Splitter{grid, weights, tree}.build(glm::ivec3(0), grid, parts, 0);
    return tree;
}

KdTree splitBrkFile(const BrkFile& file, int parts) {
    const BrickLayout& layout = file.layout(0);
    glm::ivec3 grid = layout.gridDims();
    std::vector<uint64_t> weights(size_t(grid.x) * size_t(grid.y) * size_t(grid.z));
    for (int z = 0; z < grid.z; ++z)
        for (int y = 0; y < grid.y; ++y)
            for (int x = 0; x < grid.x; ++x) {
                size_t i = (size_t(z) * size_t(grid.y) + size_t(y)) * size_t(grid.x) + size_t(x);
                weights[i] =
                    file.record(0, layout.brickIndex({x, y, z})).kind == uint8_t(BrickKind::Data);
            }
    return splitBrickGrid(grid, layout.brickSize, weights, parts);
}

RenderPart partBox(const KdTree& tree, int part) {
    if (part < 0 || part >= tree.parts) throw InputError("no such part of the k-d split");
    RenderPart box;
    // Down from the root: each split on the way bounds one side.
    int node = 0;
    while (tree.nodes[size_t(node)].part < 0) {
        const KdTree::Node& n = tree.nodes[size_t(node)];
        double plane = double(n.split) * double(tree.brickSize);
        bool inLow = part < tree.nodes[size_t(n.high)].first;
        if (inLow) {
            box.hi[n.axis] = plane;
            node = n.low;
        } else {
            box.lo[n.axis] = plane;
            node = n.high;
        }
    }
    return box;
}

std::vector<int> visibilityOrder(const KdTree& tree, glm::dvec3 eyeBox) {
    std::vector<int> order;
    std::vector<int> stack{0};
    while (!stack.empty()) {
        int node = stack.back();
        stack.pop_back();
        const KdTree::Node& n = tree.nodes[size_t(node)];
        if (n.part >= 0) {
            order.push_back(n.part);
            continue;
        }
        bool lowFirst = eyeBox[n.axis] < double(n.split) * double(tree.brickSize);
        // The stack pops the last pushed first.
        stack.push_back(lowFirst ? n.high : n.low);
        stack.push_back(lowFirst ? n.low : n.high);
    }
    return order;
}

}  // namespace brickray
