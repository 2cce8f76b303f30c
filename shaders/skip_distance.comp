/* skip_distance.comp: one pass of the separable Chebyshev distance transform, one invocation
 * per scanline along br_pass.x (no barriers, no shared memory: both are very slow on CPU GL
 * drivers). br_pass.y selects which occupied regions count: 0 both sides, +1 only those ahead
 * in +axis, -1 only those ahead in -axis (the one-sided passes of the octant maps).
 * First pass (br_pass.z == 1): input is occupancy, two sweeps. Later passes:
 * D(k) = min over m of max(|m|, D_in(k + m)), stopping once |m| reaches the best so far. */
#include "br_shared.h"

layout(local_size_x = BR_SKIP_LINE_GROUP) in;

layout(r8ui, binding = BR_IMAGE_MAP_IN) uniform readonly uimage3D br_in;
layout(r8ui, binding = BR_IMAGE_MAP_OUT) uniform uimage3D br_out;

uniform ivec4 br_pass; /* x: axis, y: direction, z: first pass */
uniform ivec4 br_dims; /* xyz: regions per axis */

ivec3 br_cell(ivec3 base, int axis, int k) {
    ivec3 p = base;
    p[axis] = k;
    return p;
}

/* Sweep in direction `step` (+1: from k = 0 up; -1: from the end down): distance to the
 * nearest occupied cell at or behind k in the sweep, min-combined with what br_out holds. */
void br_sweep(ivec3 base, int axis, int n, int step, bool combine) {
    int d = BR_MAX_DISTANCE;
    for (int j = 0; j < n; ++j) {
        int k = step > 0 ? j : n - 1 - j;
        ivec3 p = br_cell(base, axis, k);
        d = imageLoad(br_in, p).r != 0u ? 0 : min(d + 1, BR_MAX_DISTANCE);
        int v = combine ? min(d, int(imageLoad(br_out, p).r)) : d;
        imageStore(br_out, p, uvec4(uint(v)));
    }
}

void main() {
    int axis = br_pass.x, dir = br_pass.y;
    int a0 = axis == 0 ? 1 : 0, a1 = axis == 2 ? 1 : 2;
    int line = int(gl_GlobalInvocationID.x);
    if (line >= br_dims[a0] * br_dims[a1]) return;
    ivec3 base = ivec3(0);
    base[a0] = line % br_dims[a0];
    base[a1] = line / br_dims[a0];
    int n = br_dims[axis];
    if (br_pass.z == 1) {
        /* Occupied ahead in +axis is found by sweeping down from the end, and vice versa. */
        if (dir >= 0) br_sweep(base, axis, n, -1, false);
        if (dir <= 0) br_sweep(base, axis, n, +1, dir == 0);
        return;
    }
    for (int k = 0; k < n; ++k) {
        int best = BR_MAX_DISTANCE;
        for (int m = 0; m < best; ++m) {
            if (dir >= 0 && k + m < n) best = min(best, max(m, int(imageLoad(br_in, br_cell(base, axis, k + m)).r)));
            if (dir <= 0 && (m > 0 || dir < 0) && k - m >= 0)
                best = min(best, max(m, int(imageLoad(br_in, br_cell(base, axis, k - m)).r)));
        }
        imageStore(br_out, br_cell(base, axis, k), uvec4(uint(best)));
    }
}
