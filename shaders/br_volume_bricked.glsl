/* br_volume_bricked.glsl: sampling through the page table into the brick-pool atlas, and the
 * empty-space skipping that only a bricked volume has (br_trySkip).
 * Box coordinate u lies in brick floor(u / B); a slot holds the brick's B^3 interior plus an
 * apron of A voxels per side, so trilinear filtering at any u inside the brick reads only the
 * slot's own texels. */
#ifndef BR_SHARED_H
#error "br_volume_bricked.glsl needs br_shared.h included first"
#endif

layout(binding = BR_UNIT_ATLAS) uniform sampler3D br_atlas;
layout(binding = BR_UNIT_PAGE_TABLE) uniform usampler3D br_pageTable;
layout(binding = BR_UNIT_CONSTANTS) uniform sampler3D br_constants;

/* The brick a ray is in and what the page table said about it. */
struct BrCursor {
    ivec3 brick;
    uint kind;
    vec3 slotTexel;   /* atlas texel of the brick's first interior voxel (resident) */
    float constant;   /* value of a constant brick */
    uint entered;     /* bricks entered so far */
};

BrCursor br_beginRay() { return BrCursor(ivec3(-1), BR_PAGE_EMPTY, vec3(0.0), 0.0, 0u); }
uint br_cursorBricks(BrCursor c) { return c.entered; }

/* Reads the page-table entry of brick b into the cursor. */
void br_enterBrick(inout BrCursor c, ivec3 b) {
    uint entry = texelFetch(br_pageTable, b, 0).r;
    c.brick = b;
    c.kind = entry >> BR_PAGE_KIND_SHIFT;
    uint payload = entry & BR_PAGE_PAYLOAD_MASK;
    c.entered++;
    if (c.kind == BR_PAGE_RESIDENT) {
        ivec3 slot = ivec3(payload & BR_SLOT_COORD_MASK, (payload >> BR_SLOT_COORD_BITS) & BR_SLOT_COORD_MASK,
                           payload >> (2u * BR_SLOT_COORD_BITS));
        c.slotTexel = vec3(slot * br_p.brick.z + br_p.brick.y);
    } else if (c.kind == BR_PAGE_CONSTANT) {
        ivec3 t = ivec3(int(payload) % BR_CONSTANTS_WIDTH, int(payload) / BR_CONSTANTS_WIDTH, 0);
        c.constant = texelFetch(br_constants, t, 0).r;
    }
}

/* Last lattice index whose sample lies before the ray leaves the box [lo, hi] (box units)
 * through its nearest exit face; max() guarantees progress when rounding puts the face
 * behind i. */
int br_lastIndexInBox(vec3 lo, vec3 hi, vec3 o, vec3 d, float dt, int i) {
    float tExit = 3.0e38;
    for (int a = 0; a < 3; ++a)
        if (d[a] != 0.0) tExit = min(tExit, ((d[a] > 0.0 ? hi[a] : lo[a]) - o[a]) / d[a]);
    return max(i, int(ceil(tExit / dt)) - 1);
}

/* The normalised value at u from the cursor's brick (which must hold u). */
float br_sampleInBrick(BrCursor c, ivec3 b, vec3 u) {
    if (c.kind == BR_PAGE_CONSTANT) return c.constant;
#if BR_INTERP == BR_INTERP_NEAREST
    ivec3 v = clamp(ivec3(floor(u)), ivec3(0), br_p.volumeDims.xyz - 1);
    return texelFetch(br_atlas, ivec3(c.slotTexel) + v - b * br_p.brick.x, 0).r;
#elif BR_INTERP == BR_INTERP_LINEAR_EXACT
    {
        /* Weights and the lower corner come from u alone, never from the slot's position, so
         * the result is bit-identical to the dense variant wherever the brick lands. */
        vec3 p = u - 0.5;
        ivec3 v0 = ivec3(floor(p));
        vec3 f = p - vec3(v0);
        ivec3 t0 = ivec3(c.slotTexel) + v0 - b * br_p.brick.x;
        float s[8];
        for (int k = 0; k < 8; ++k) s[k] = texelFetch(br_atlas, t0 + ivec3(k & 1, (k >> 1) & 1, k >> 2), 0).r;
        return br_trilinear(s, f);
    }
#else
    vec3 origin = vec3(b * br_p.brick.x);
    return textureLod(br_atlas, (c.slotTexel + (u - origin)) * br_p.atlasInvSize.xyz, 0.0).r;
#endif
}

ivec3 br_brickOf(vec3 u) { return clamp(ivec3(floor(u / float(br_p.brick.x))), ivec3(0), br_p.gridDims.xyz - 1); }

/* The lattice sample at u. On false the sample lies in a brick with no data; i is moved to the
 * last lattice index before the brick's exit so that ++i lands on the first one past it. */
bool br_sampleVolume(inout BrCursor c, vec3 o, vec3 d, float dt, vec3 u, inout int i, out float n) {
    ivec3 b = br_brickOf(u);
    if (b != c.brick) br_enterBrick(c, b);
    n = 0.0;
    if (c.kind == BR_PAGE_EMPTY || c.kind == BR_PAGE_MISSING) {
        vec3 lo = vec3(b * br_p.brick.x);
        i = br_lastIndexInBox(lo, lo + float(br_p.brick.x), o, d, dt, i);
        return false;
    }
    n = br_sampleInBrick(c, b, u);
    return true;
}

/* A sample anywhere (isosurface refinement and gradients), clamped to the volume's box the way
 * a clamp-to-edge texture is; false where there is no data. */
bool br_sampleAt(vec3 u, out float n) {
    u = clamp(u, vec3(0.0), br_p.boxDims.xyz);
    BrCursor c = br_beginRay();
    ivec3 b = br_brickOf(u);
    br_enterBrick(c, b);
    n = 0.0;
    if (c.kind == BR_PAGE_EMPTY || c.kind == BR_PAGE_MISSING) return false;
    n = br_sampleInBrick(c, b, u);
    return true;
}

#include "br_skip.glsl"
