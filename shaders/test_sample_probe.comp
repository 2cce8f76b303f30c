/* test_sample_probe.comp: evaluates the ray caster's own volume-sampling function at positions
 * a test chooses (one invocation per position), so that sampling at brick faces can be
 * checked against an analytic field without going through compositing. */
#include "br_shared.h"
#include "br_raycast_common.glsl"

layout(local_size_x = 64) in;

#if BR_DENSE
#include "br_volume_dense.glsl"
#else
#include "br_volume_bricked.glsl"
#endif

layout(std430, binding = BR_BIND_DEBUG) buffer BrProbeBlock {
    uint br_probeCount;
    uint br_pad0, br_pad1, br_pad2;
    vec4 br_probe[]; /* in: xyz box position; out: w = sampled normalised value */
};

void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= br_probeCount) return;
    vec3 u = br_probe[k].xyz;
    BrCursor cursor = br_beginRay();
    int i = 0;
    float n = -1.0;
    if (!br_sampleVolume(cursor, vec3(0.0), vec3(1.0), 1.0, u, i, n)) n = -1.0;
    br_probe[k].w = n;
}
