/* br_volume_bricked.glsl: sampling through the page table into the brick-pool atlas, and the
 * empty-space skipping that only a bricked volume has (br_trySkip).
 * Box coordinate u lies in brick floor(u / B); a slot holds the brick's B^3 interior plus an
 * apron of A voxels per side, so trilinear filtering at any u inside the brick reads only the
 * slot's own texels. */
#ifndef BR_SHARED_H
#error "br_volume_bricked.glsl needs br_shared.h included first"
#endif
#define BR_VOLUME_BRICKED_GLSL

layout(binding = BR_UNIT_ATLAS) uniform sampler3D br_atlas;
layout(binding = BR_UNIT_PAGE_TABLE) uniform usampler3D br_pageDirectory;
layout(binding = BR_UNIT_PAGE_BLOCKS) uniform usampler3D br_pageBlocks;
layout(binding = BR_UNIT_CONSTANTS) uniform sampler3D br_constants;

/* The brick a ray is in and what the page table said about it. With levels of detail, `brick`
 * is the brick of the level the samples want (`want`) and `level` the level it was drawn from. */
struct BrCursor {
    ivec3 brick;
    uint kind;
    vec3 slotTexel;   /* atlas texel of the brick's first interior voxel (resident) */
    float constant;   /* value of a constant brick */
    uint entered;     /* bricks entered so far */
    int want, level;  /* level of detail wanted and drawn (0 without BR_LOD) */
    ivec3 drawn;      /* the brick drawn, in its level */
    uint coarser;     /* bricks entered that were drawn from a coarser level */
};

BrCursor br_beginRay() { return BrCursor(ivec3(-1), BR_PAGE_EMPTY, vec3(0.0), 0.0, 0u, -1, 0, ivec3(-1), 0u); }
uint br_cursorBricks(BrCursor c) { return c.entered; }
uint br_cursorCoarser(BrCursor c) { return c.coarser; }

/* Decodes a resident or constant page-table entry into the cursor. */
void br_decodeEntry(inout BrCursor c, uint entry) {
    c.kind = br_entryKind(entry);
    uint payload = br_entryPayload(entry);
    if (c.kind == BR_PAGE_RESIDENT) {
        ivec3 slot = ivec3(br_entrySlot(entry));
        c.slotTexel = vec3(slot * br_p.brick.z + br_p.brick.y);
    } else if (c.kind == BR_PAGE_CONSTANT) {
        ivec3 t = ivec3(int(payload) % BR_CONSTANTS_WIDTH, int(payload) / BR_CONSTANTS_WIDTH, 0);
        c.constant = texelFetch(br_constants, t, 0).r;
    }
}

/* The page-table entry at stacked page coordinates p (>= 0): the directory entry of p's block,
 * which is the entry itself for a uniform block, else a second fetch from the block atlas. Once
 * per brick entered, never per sample. */
uint br_pageLookup(ivec3 p) {
    uint d = texelFetch(br_pageDirectory, p / BR_PAGE_BLOCK, 0).r;
    if (!br_dirIsBlock(d)) return d;
    ivec3 block = ivec3(br_dirBlock(d)) * BR_PAGE_BLOCK;
    return texelFetch(br_pageBlocks, block + (p & (BR_PAGE_BLOCK - 1)), 0).r;
}

/* Reads the page-table entry of brick b (level 0) into the cursor. */
void br_enterBrick(inout BrCursor c, ivec3 b) {
    c.brick = b;
    c.drawn = b;
    c.level = 0;
    c.entered++;
    br_decodeEntry(c, br_pageLookup(b));
}

#if BR_LOD
layout(std430, binding = BR_BIND_FEEDBACK) buffer BrFeedbackBlock { uint br_feedback[]; };
layout(std430, binding = BR_BIND_REQUEST_STAMPS) buffer BrRequestStampBlock { uint br_requestStamp[]; };
layout(std430, binding = BR_BIND_USED_STAMPS) buffer BrUsedStampBlock { uint br_usedStamp[]; };

/* The level the current sample wants (br_sampleAt reads it for refinement and gradients). */
int br_wantLevel = 0;

/* The coarsest level whose voxel is no larger than the pixel footprint at t (from the ray's
 * origin, br_rayStart from the eye) times the bias,
 * moved by the manager's level shift, within the levels there are. */
int br_levelAt(float t) {
    float footprint = max(br_rayStart + t, 0.0) * br_p.lodParams.x * br_p.lodParams.y;
    int level = footprint > 1.0 ? int(floor(log2(footprint))) : 0;
    return clamp(level + br_p.pool.z, 0, br_p.residency.w - 1);
}

ivec3 br_brickAtLevel(vec3 u, int level) {
    float edge = float(br_p.brick.x << level);
    return clamp(ivec3(floor(u / edge)), ivec3(0), br_p.levelGrid[level].xyz - 1);
}

uint br_pageEntry(int level, ivec3 b) {
    return br_pageLookup(b + ivec3(0, 0, br_p.levelGrid[level].w));
}

/* Asks for a missing brick once per frame (the stamp dedupes across rays); bad bricks are
 * reported too, flagged, so that the host can tell what was drawn coarser. */
void br_request(uint payload) {
    uint id = br_missingId(payload);
    uint frame = uint(br_p.residency.x);
    if (atomicExchange(br_requestStamp[id], frame) == frame) return;
    uint k = atomicAdd(br_feedback[0], 1u);
    if (k < uint(br_p.residency.y)) br_feedback[2u + k] = payload;
}

/* Marks a slot used in this frame, once. */
void br_markUsed(ivec3 slot) {
    uint s = uint(slot.x + br_p.pool.x * (slot.y + br_p.pool.y * slot.z));
    uint frame = uint(br_p.residency.x);
    if (atomicExchange(br_usedStamp[s], frame) == frame) return;
    uint k = atomicAdd(br_feedback[1], 1u);
    if (k < uint(br_p.residency.z)) br_feedback[2u + uint(br_p.residency.y) + k] = s;
}

/* Enters the brick of level `want` holding u: a missing brick is requested and drawn from the
 * finest coarser level that has something (nothing at all: drawn as empty). */
void br_enterLod(inout BrCursor c, vec3 u, int want) {
    c.want = want;
    c.brick = br_brickAtLevel(u, want);
    c.entered++;
    int level = want;
    ivec3 b = c.brick;
    uint entry = br_pageEntry(level, b);
    while (br_entryKind(entry) == BR_PAGE_MISSING) {
        if (level == want) br_request(br_entryPayload(entry));
        if (level + 1 >= br_p.residency.w) {
            /* Nothing at any level: draw the wanted brick as empty (and skip only it). */
            entry = br_encodeEntry(BR_PAGE_EMPTY, 0u);
            level = want;
            b = c.brick;
            break;
        }
        ++level;
        b = br_brickAtLevel(u, level);
        entry = br_pageEntry(level, b);
    }
    if (level > want) c.coarser++;
    c.level = level;
    c.drawn = b;
    br_decodeEntry(c, entry);
    if (c.kind == BR_PAGE_RESIDENT) br_markUsed(ivec3(br_entrySlot(entry)));
}
#endif

/* Last lattice index whose sample lies before the ray leaves the box [lo, hi] (box units)
 * through its nearest exit face; max() guarantees progress when rounding puts the face
 * behind i. */
int br_lastIndexInBox(vec3 lo, vec3 hi, vec3 o, vec3 d, float dt, int i) {
    float tExit = 3.0e38;
    for (int a = 0; a < 3; ++a)
        if (d[a] != 0.0) tExit = min(tExit, ((d[a] > 0.0 ? hi[a] : lo[a]) - o[a]) / d[a]);
    return max(i, int(ceil(tExit / dt)) - 1);
}

/* The normalised value at u (box coordinates of level 0) from the cursor's drawn brick, which
 * must hold u. */
float br_sampleInBrick(BrCursor c, vec3 u) {
    if (c.kind == BR_PAGE_CONSTANT) return c.constant;
    ivec3 b = c.drawn;
#if BR_LOD
    u /= float(1 << c.level);
    ivec3 dims = br_p.levelDims[c.level].xyz;
#else
    ivec3 dims = br_p.volumeDims.xyz;
#endif
#if BR_INTERP == BR_INTERP_NEAREST
    ivec3 v = clamp(ivec3(floor(u)), ivec3(0), dims - 1);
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
#if BR_LOD
    int want = br_levelAt(float(i) * dt);
    br_wantLevel = want;
    if (want != c.want || br_brickAtLevel(u, want) != c.brick) br_enterLod(c, u, want);
#else
    ivec3 b = br_brickOf(u);
    if (b != c.brick) br_enterBrick(c, b);
#endif
    n = 0.0;
    if (c.kind == BR_PAGE_EMPTY || c.kind == BR_PAGE_MISSING) {
        /* The empty brick of the level drawn, in level-0 units. */
        float edge = float(br_p.brick.x << c.level);
        vec3 lo = vec3(c.drawn) * edge;
        i = br_lastIndexInBox(lo, lo + edge, o, d, dt, i);
        return false;
    }
    n = br_sampleInBrick(c, u);
    return true;
}

/* A sample anywhere (isosurface refinement and gradients), clamped to the volume's box the way
 * a clamp-to-edge texture is; false where there is no data. */
bool br_sampleAt(vec3 u, out float n) {
    u = clamp(u, vec3(0.0), br_p.boxDims.xyz);
    BrCursor c = br_beginRay();
#if BR_LOD
    br_enterLod(c, u, br_wantLevel);
#else
    br_enterBrick(c, br_brickOf(u));
#endif
    n = 0.0;
    if (c.kind == BR_PAGE_EMPTY || c.kind == BR_PAGE_MISSING) return false;
    n = br_sampleInBrick(c, u);
    return true;
}

/* Lattice sample i as br_sampleVolume would take it (at the level it wants), without moving a
 * cursor: the isosurface's sample before a landing point, compared as method none compares it. */
bool br_sampleLattice(vec3 o, vec3 d, float dt, int i, out float n) {
#if BR_LOD
    int current = br_wantLevel;
    br_wantLevel = br_levelAt(float(i) * dt);
    bool ok = br_sampleAt(o + (float(i) * dt) * d, n);
    br_wantLevel = current;
    return ok;
#else
    return br_sampleAt(o + (float(i) * dt) * d, n);
#endif
}

#include "br_skip.glsl"
