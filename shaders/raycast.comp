/* raycast.comp: direct volume rendering, one invocation per pixel, front to back along one
 * global sample lattice per ray (t_i = i * dt from the eye, integer i). BR_DENSE selects the
 * dense-texture variant that tests use as the seam-free baseline; otherwise the volume is
 * bricked and the page table is read once per brick entered, never per sample. */
#include "br_shared.h"
#include "br_raycast_common.glsl"

layout(local_size_x = BR_RAYCAST_GROUP, local_size_y = BR_RAYCAST_GROUP) in;

#if BR_DENSE
#include "br_volume_dense.glsl"
#else
#include "br_volume_bricked.glsl"
#endif

void main() {
    ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
    if (pix.x >= br_p.imageSize.x || pix.y >= br_p.imageSize.y) return;
    vec3 o = br_p.eyeBox.xyz;
    vec3 d = br_rayDirection(pix) * br_p.invSpacing.xyz;  /* box units per unit of world t */
    float dt = br_p.eyeBox.w;
    vec4 acc = vec4(0.0);
    uint samples = 0u, hit = 0u;
    float tEnter, tExit;
    if (br_intersectBox(o, d, vec3(0.0), br_p.boxDims.xyz, tEnter, tExit)) {
        hit = 1u;
        ivec2 range = br_latticeRange(tEnter, tExit, dt);
        BrCursor cursor = br_beginRay();
        for (int i = range.x; i <= range.y; ++i) {
            vec3 u = o + (float(i) * dt) * d;
            float n;
            /* On false the sample lies in a region with no data; i is moved to the last lattice
             * index before the region's exit so that ++i lands on the first one past it. */
            if (!br_sampleVolume(cursor, o, d, dt, u, i, n)) continue;
            ++samples;
            if (isnan(n)) continue; /* NaN voxels are transparent */
            br_composite(acc, br_classify(n));
            if (acc.a >= br_p.boxDims.w) break;
        }
        br_addStat(BR_STAT_BRICKS_ENTERED, br_cursorBricks(cursor));
    }
    imageStore(br_output, pix, acc);
    br_addStat(BR_STAT_SAMPLES, samples);
    br_addStat(BR_STAT_RAYS_HIT, hit);
}
