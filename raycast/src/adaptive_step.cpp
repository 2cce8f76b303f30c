// Long steps where opacity is low: the per-shift prefix sums the shader and the CPU reference
// read to give each region its step multiplier (adaptive_step.h).
#include <brickray/raycast/adaptive_step.h>

#include <cmath>

#include <br_shared.h>
#include <brickray/raycast/skip_maps.h>

namespace brickray {

std::vector<uint32_t> adaptivePrefix(const std::vector<glm::vec4>& table, double bound) {
    const size_t n = table.size(), row = n + 1;
    std::vector<uint32_t> prefix(size_t(shared::BR_ADAPTIVE_SHIFTS) * row, 0);
    for (int s = 1; s <= shared::BR_ADAPTIVE_SHIFTS; ++s) {
        // The opacity of one step at which 2^s steps hold exactly `bound`.
        double limit = 1.0 - std::pow(1.0 - bound, std::ldexp(1.0, -s));
        uint32_t* p = prefix.data() + size_t(s - 1) * row;
        for (size_t i = 0; i < n; ++i) p[i + 1] = p[i] + (double(table[i].a) > limit ? 1u : 0u);
    }
    return prefix;
}

int adaptiveShift(const std::vector<uint32_t>& prefix, int tableSize, float cLo, float cHi) {
    if (!(cLo <= cHi)) return shared::BR_ADAPTIVE_SHIFTS;
    glm::ivec2 r = tableRange(cLo, cHi, tableSize);
    const size_t row = size_t(tableSize) + 1;
    // Limits fall as s grows, so the first s from the top that holds is the largest.
    for (int s = shared::BR_ADAPTIVE_SHIFTS; s >= 1; --s) {
        const uint32_t* p = prefix.data() + size_t(s - 1) * row;
        if (p[size_t(r.y) + 1] - p[size_t(r.x)] == 0) return s;
    }
    return 0;
}

bool adaptiveStepsMatter(const std::vector<glm::vec4>& table, const std::vector<uint32_t>& prefix) {
    uint32_t visible = 0;
    for (const glm::vec4& e : table) visible += e.a > 0.0f ? 1u : 0u;
    return prefix[table.size()] < visible;  // row 0's total: entries over a_1
}

}  // namespace brickray
