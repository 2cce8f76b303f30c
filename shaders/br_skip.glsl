/* br_skip.glsl: empty-space skipping along the global lattice. Every method only ever moves
 * the lattice index i forward past regions whose samples cannot contribute: a sample's value
 * is a convex combination of its region's footprint, so it lies in the region's [min, max], and
 * an unoccupied region maps all of that to alpha exactly 0 (or, for an isosurface, to one side
 * of the iso value). Images are therefore bit-identical to method none.
 * With levels of detail the maps are level 0's, but a coarse sample reads further: a level-k
 * voxel filters its 2^k block (max and mean both stay within the block's range), so a level-k
 * sample with its gradient reads level-0 voxels within 2^(k+1) of u. The distance maps are then
 * read with a margin of that many regions (br_lodMargin), exact because the Chebyshev distance
 * to the dilated occupied set is the distance minus the dilation; ranges of adjacent regions
 * overlap in their shared border, so the whole dilated box maps to alpha 0 (or one side of the
 * iso value) together. A leap never crosses into samples that want another level. Methods
 * without a distance map (bricks, occupancy, MIP) and 2D functions skip at level 0 only.
 * With per-level maps (BR_FLAG_LEVEL_MAPS) the distance methods also read the map of the level
 * a sample wants, built from that level's own regions, with no margin (a level-k sample reads
 * level-k voxels as a level-0 sample reads level-0 ones), and leap as far as the further of the
 * two allows: both are lossless. A coarse level's regions are C of its own voxels (one C for
 * every level k >= 1; C 2^k level-0 voxels), chosen by the host. The maps of levels 1.. lie
 * side by side in one texture per kind (levelRegions[k]: regions per axis; w: the origin along
 * the level axis in bits 0-15 and log2 of the region edge in level-0 voxels from bit 16).
 * Nothing here depends on how R (br_p.skip.z) compares with the brick size: regions may be
 * finer than a brick or 2B, 4B ... (the bricks method reads its own per-brick map, which
 * skip_brick_occupancy.comp fills from the regions either way). */
#ifndef BR_VOLUME_BRICKED_GLSL
#error "br_skip.glsl needs br_volume_bricked.glsl (which includes it at its end)"
#endif

layout(binding = BR_UNIT_MINMAX) uniform sampler3D br_regionMinMax;
layout(binding = BR_UNIT_OCCUPANCY) uniform usampler3D br_occupancy;
layout(binding = BR_UNIT_BRICK_OCC) uniform usampler3D br_brickOccupancy;
layout(binding = BR_UNIT_DISTANCE) uniform usampler3D br_distance;
layout(binding = BR_UNIT_OCTANTS) uniform usampler3D br_octants;
layout(binding = BR_UNIT_LEVEL_DISTANCE) uniform usampler3D br_levelDistance;
layout(binding = BR_UNIT_LEVEL_OCTANTS) uniform usampler3D br_levelOctants;

struct BrSkip {
    ivec3 lastCell;    /* region (or brick) last classified */
    bool transparent;  /* the last sample taken contributed nothing */
    int octant;        /* bit 0: d.x < 0, bit 1: d.y < 0, bit 2: d.z < 0 */
    uint mapReads, leaps;
};

BrSkip br_beginSkip(vec3 d) {
    int octant = (d.x < 0.0 ? 1 : 0) | (d.y < 0.0 ? 2 : 0) | (d.z < 0.0 ? 4 : 0);
    return BrSkip(ivec3(-1), true, octant, 0u, 0u);
}

ivec3 br_regionOf(vec3 u) { return clamp(ivec3(floor(u / float(br_p.skip.z))), ivec3(0), br_p.regionDims.xyz - 1); }

#if BR_LOD
/* Level-0 regions beyond its own that a sample of `level` may read (see the top of the file). */
int br_lodMargin(int level) {
    int R = br_p.skip.z;
    return level == 0 ? 0 : ((2 << level) - 1 + R - 1) / R;
}

/* The last lattice index in [i, j] whose sample wants `level` (levels never fall along a ray:
 * br_levelAt grows with t), by bisection on that monotone predicate. */
int br_lastIndexAtLevel(int i, int j, int level, float dt) {
    if (br_levelAt(float(j) * dt) == level) return j;
    int lo = i, hi = j; /* level(lo) == level, level(hi) > level */
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (br_levelAt(float(mid) * dt) == level) lo = mid;
        else hi = mid;
    }
    return lo;
}
#endif

/* A skip from lattice index i to j, cut short where the samples start to want another level. */
int br_keepLevel(int i, int j, float dt) {
#if BR_LOD
    return br_lastIndexAtLevel(i, j, br_levelAt(float(i) * dt), dt);
#else
    return j;
#endif
}

/* Leap out of the empty box of regions that distance dist around region r guarantees:
 * within Chebyshev radius dist - 1 (isotropic), or dist - 1 regions forward in the ray's
 * octant (anisotropic). Either way the ray leaves it through the forward faces at
 * r + dist (d > 0) or r - dist + 1 (d < 0), in regions. */
int br_leap(ivec3 r, int dist, float R, vec3 o, vec3 d, float dt, int i) {
    vec3 lo = vec3(r - dist + 1) * R, hi = vec3(r + dist) * R;
    return br_lastIndexInBox(lo, hi, o, d, dt, i);
}

/* The last lattice index of the leap that a distance map guarantees from region r (regions of
 * `edge` box units, `dims` per axis, at `origin` in its texture, octant maps `stride` apart:
 * level 0's own maps, or a coarse level's in the level stacks), for samples that read
 * `margin` regions beyond their own; -1 when the map allows none. */
int br_mapLeap(BrSkip s, bool stacked, ivec3 r, ivec3 dims, ivec3 origin, ivec3 stride, float edge,
               int margin, vec3 o, vec3 d, float dt, int i) {
#if BR_METHOD == BR_METHOD_CHEBYSHEV_ANISO
    /* The octant map read `margin` regions behind r covers the forward box dilated by margin
     * on every side once 2 * margin is taken off (clamping at the grid only shortens it). */
    ivec3 back = clamp(r - margin * ivec3(1 - 2 * (ivec3(s.octant) >> ivec3(0, 1, 2) & 1)), ivec3(0),
                       dims - 1);
    ivec3 at = origin + back + s.octant * stride;
    int dist = int(stacked ? texelFetch(br_levelOctants, at, 0).r : texelFetch(br_octants, at, 0).r) -
               2 * margin;
#elif BR_METHOD == BR_METHOD_VOXEL_CLASSIFIED
    int dist = int(texelFetch(br_distance, r, 0).r); /* lossy by design: no margin */
#else
    ivec3 at = origin + r;
    int dist = int(stacked ? texelFetch(br_levelDistance, at, 0).r : texelFetch(br_distance, at, 0).r) -
               margin;
#endif
    return dist <= 0 ? -1 : br_leap(r, dist, edge, o, d, dt, i);
}

/* Whether `cell` (a region or a brick) is not the one last classified: then it becomes that one
 * and its map read counts. */
bool br_enterCell(inout BrSkip s, ivec3 cell) {
    if (cell == s.lastCell) return false;
    s.lastCell = cell;
    s.mapReads++;
    return true;
}

/* Skips from lattice index i to j, cut short where the samples start to want another level. */
bool br_skipTo(inout BrSkip s, inout int i, int j, float dt) {
    i = br_keepLevel(i, j, dt);
    s.leaps++;
    return true;
}

/* Skips the rest of the empty cell [cell, cell + 1] * edge (box units). */
bool br_skipCell(inout BrSkip s, ivec3 cell, float edge, vec3 o, vec3 d, float dt, inout int i) {
    return br_skipTo(s, i, br_lastIndexInBox(vec3(cell) * edge, vec3(cell + 1) * edge, o, d, dt, i), dt);
}

/* True when the sample at lattice index i (position u) may be skipped; then i is moved to the
 * last index to skip, so that ++i lands on the first sample past the empty space. */
bool br_trySkip(inout BrSkip s, vec3 o, vec3 d, float dt, vec3 u, inout int i, float mipMax) {
#if BR_METHOD == BR_METHOD_NONE
    return false;
#else
    float R = float(br_p.skip.z);
#if BR_LOD
    int want = br_levelAt(float(i) * dt);
    int margin = br_lodMargin(want);
#if BR_MODE == BR_MODE_MIP || BR_METHOD == BR_METHOD_BRICKS || BR_METHOD == BR_METHOD_OCCUPANCY || BR_TF2D
    if (margin > 0) return false;
#endif
#else
    const int margin = 0;
#endif
#if BR_MODE == BR_MODE_MIP
    /* A region whose max cannot raise the running maximum is skipped one region at a time; the
     * margin keeps a float rounding of max / scale from skipping an equal sample. */
    ivec3 r = br_regionOf(u);
    if (!br_enterCell(s, r)) return false;
    float maxN = texelFetch(br_regionMinMax, r, 0).g * br_p.modeParams.y;
    if (!(maxN + 1e-6 * max(1.0, abs(maxN)) <= mipMax)) return false;
    return br_skipCell(s, r, R, o, d, dt, i);
#elif BR_METHOD == BR_METHOD_BRICKS
    ivec3 b = br_brickOf(u);
    if (!br_enterCell(s, b) || texelFetch(br_brickOccupancy, b, 0).r != 0u) return false;
    return br_skipCell(s, b, float(br_p.brick.x), o, d, dt, i);
#elif BR_METHOD == BR_METHOD_OCCUPANCY
    ivec3 r = br_regionOf(u);
    if (!br_enterCell(s, r) || texelFetch(br_occupancy, r, 0).r != 0u) return false;
    return br_skipCell(s, r, R, o, d, dt, i);
#else
    /* Distance maps, with the paper's improved resume: re-read the maps only when a transparent
     * sample lands in a new region (or wants another level). */
    ivec3 r = br_regionOf(u);
#if BR_LOD
    if (!s.transparent || !br_enterCell(s, r + ivec3(0, 0, want << 16))) return false;
#else
    if (!s.transparent || !br_enterCell(s, r)) return false;
#endif
    int j = br_mapLeap(s, false, r, br_p.regionDims.xyz, ivec3(0), br_p.octantStride.xyz, R, margin,
                       o, d, dt, i);
#if BR_LOD && BR_METHOD != BR_METHOD_VOXEL_CLASSIFIED
    if (want > 0 && (br_p.skip.w & BR_FLAG_LEVEL_MAPS) != 0) {
        /* The wanted level's own map (no margin), where it leaps further. */
        ivec4 level = br_p.levelRegions[want];
        float edge = float(1 << (level.w >> 16));
        ivec3 rk = clamp(ivec3(floor(u / edge)), ivec3(0), level.xyz - 1);
        ivec3 axes = ivec3(0, 1, 2);
        int octantAxis = br_p.regionDims.w >> 2;
        ivec3 origin = ivec3(equal(axes, ivec3(br_p.regionDims.w & 3))) * (level.w & 0xffff);
        ivec3 stride = ivec3(equal(axes, ivec3(octantAxis))) * level[octantAxis];
        j = max(j, br_mapLeap(s, true, rk, level.xyz, origin, stride, edge, 0, o, d, dt, i));
    }
#endif
    if (j < 0) return false;
    return br_skipTo(s, i, j, dt);
#endif
#endif
}

/* Whether the region holding u is empty for the current classification (statistics only). */
bool br_inEmptyRegion(vec3 u) { return texelFetch(br_occupancy, br_regionOf(u), 0).r == 0u; }
