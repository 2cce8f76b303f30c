#include <brickray/bricking/brick_layout.h>

#include <cmath>

#include <brickray/core/error.h>

namespace brickray {

BrickLayout::BrickLayout(glm::ivec3 dims, int b, int a) : volumeDims(dims), brickSize(b), apron(a) {
    if (dims.x < 1 || dims.y < 1 || dims.z < 1)
        throw InputError("volume dimensions must be at least 1");
    if (b < 1) throw InputError("brick size must be at least 1");
    if (a < 0 || a > b) throw InputError("apron must be between 0 and the brick size");
}

size_t BrickLayout::brickCount() const {
    glm::ivec3 g = gridDims();
    return size_t(g.x) * size_t(g.y) * size_t(g.z);
}

size_t BrickLayout::brickIndex(glm::ivec3 b) const {
    glm::ivec3 g = gridDims();
    return (size_t(b.z) * size_t(g.y) + size_t(b.y)) * size_t(g.x) + size_t(b.x);
}

glm::ivec3 BrickLayout::brickCoord(size_t index) const {
    glm::ivec3 g = gridDims();
    size_t gx = size_t(g.x), gy = size_t(g.y);
    return {int(index % gx), int((index / gx) % gy), int(index / (gx * gy))};
}

glm::ivec3 BrickLayout::storedCoord(size_t i) const {
    size_t edge = size_t(storedEdge());
    return {int(i % edge), int(i / edge % edge), int(i / (edge * edge))};
}

glm::ivec3 BrickLayout::brickOfPoint(glm::dvec3 u) const {
    glm::ivec3 b(glm::floor(u / double(brickSize)));
    return glm::clamp(b, glm::ivec3(0), gridDims() - 1);
}

}  // namespace brickray
