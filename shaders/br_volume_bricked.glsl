/* br_volume_bricked.glsl: sampling through the page table into the brick-pool atlas.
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

/* Last lattice index whose sample still lies in brick b: the ray leaves the brick's box at
 * its nearest exit face; max() guarantees progress when rounding puts that face behind i. */
int br_lastIndexInBrick(ivec3 b, vec3 o, vec3 d, float dt, int i) {
    vec3 lo = vec3(b * br_p.brick.x), hi = lo + float(br_p.brick.x);
    float tExit = 3.0e38;
    for (int a = 0; a < 3; ++a)
        if (d[a] != 0.0) tExit = min(tExit, ((d[a] > 0.0 ? hi[a] : lo[a]) - o[a]) / d[a]);
    return max(i, int(ceil(tExit / dt)) - 1);
}

bool br_sampleVolume(inout BrCursor c, vec3 o, vec3 d, float dt, vec3 u, inout int i, out float n) {
    ivec3 b = clamp(ivec3(floor(u / float(br_p.brick.x))), ivec3(0), br_p.gridDims.xyz - 1);
    if (b != c.brick) br_enterBrick(c, b);
    n = 0.0;
    if (c.kind == BR_PAGE_EMPTY || c.kind == BR_PAGE_MISSING) {
        i = br_lastIndexInBrick(b, o, d, dt, i);
        return false;
    }
    if (c.kind == BR_PAGE_CONSTANT) {
        n = c.constant;
        return true;
    }
    vec3 origin = vec3(b * br_p.brick.x);
    if (br_p.imageSize.z == BR_INTERP_NEAREST) {
        ivec3 v = clamp(ivec3(floor(u)), ivec3(0), br_p.volumeDims.xyz - 1);
        n = texelFetch(br_atlas, ivec3(c.slotTexel) + v - b * br_p.brick.x, 0).r;
    } else if (br_p.imageSize.z == BR_INTERP_LINEAR_EXACT) {
        /* Weights and the lower corner come from u alone, never from the slot's position, so
         * the result is bit-identical to the dense variant wherever the brick lands. */
        vec3 p = u - 0.5;
        ivec3 v0 = ivec3(floor(p));
        vec3 f = p - vec3(v0);
        ivec3 t0 = ivec3(c.slotTexel) + v0 - b * br_p.brick.x;
        float s[8];
        for (int k = 0; k < 8; ++k) s[k] = texelFetch(br_atlas, t0 + ivec3(k & 1, (k >> 1) & 1, k >> 2), 0).r;
        n = br_trilinear(s, f);
    } else {
        n = textureLod(br_atlas, (c.slotTexel + (u - origin)) * br_p.atlasInvSize.xyz, 0.0).r;
    }
    return true;
}
