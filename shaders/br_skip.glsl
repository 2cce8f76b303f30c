/* br_skip.glsl: empty-space skipping along the global lattice. Every method only ever moves
 * the lattice index i forward past regions whose samples cannot contribute: a sample's value
 * is a convex combination of its region's footprint, so it lies in the region's [min, max], and
 * an unoccupied region maps all of that to alpha exactly 0 (or, for an isosurface, to one side
 * of the iso value). Images are therefore bit-identical to method none. */
#ifndef BR_SHARED_H
#error "br_skip.glsl needs br_shared.h included first"
#endif

layout(binding = BR_UNIT_MINMAX) uniform sampler3D br_regionMinMax;
layout(binding = BR_UNIT_OCCUPANCY) uniform usampler3D br_occupancy;
layout(binding = BR_UNIT_BRICK_OCC) uniform usampler3D br_brickOccupancy;
layout(binding = BR_UNIT_DISTANCE) uniform usampler3D br_distance;
layout(binding = BR_UNIT_OCTANTS) uniform usampler3D br_octants;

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

uint br_octantDistance(int s, ivec3 r) { return texelFetch(br_octants, r + s * br_p.octantStride.xyz, 0).r; }

/* Leap out of the empty box of regions that distance dist around region r guarantees:
 * within Chebyshev radius dist - 1 (isotropic), or dist - 1 regions forward in the ray's
 * octant (anisotropic). Either way the ray leaves it through the forward faces at
 * r + dist (d > 0) or r - dist + 1 (d < 0), in regions. */
int br_leap(ivec3 r, int dist, vec3 o, vec3 d, float dt, int i) {
    float R = float(br_p.skip.z);
    vec3 lo = vec3(r - dist + 1) * R, hi = vec3(r + dist) * R;
    return br_lastIndexInBox(lo, hi, o, d, dt, i);
}

/* True when the sample at lattice index i (position u) may be skipped; then i is moved to the
 * last index to skip, so that ++i lands on the first sample past the empty space. */
bool br_trySkip(inout BrSkip s, vec3 o, vec3 d, float dt, vec3 u, inout int i, float mipMax) {
#if BR_METHOD == BR_METHOD_NONE
    return false;
#else
    float R = float(br_p.skip.z);
#if BR_MODE == BR_MODE_MIP
    {
        /* A region whose max cannot raise the running maximum is skipped one region at a time;
         * the margin keeps a float rounding of max / scale from skipping an equal sample. */
        ivec3 r = br_regionOf(u);
        if (r == s.lastCell) return false;
        s.lastCell = r;
        s.mapReads++;
        float maxN = texelFetch(br_regionMinMax, r, 0).g * br_p.modeParams.y;
        if (!(maxN + 1e-6 * max(1.0, abs(maxN)) <= mipMax)) return false;
        i = br_lastIndexInBox(vec3(r) * R, vec3(r + 1) * R, o, d, dt, i);
        s.leaps++;
        return true;
    }
#elif BR_METHOD == BR_METHOD_BRICKS
    {
        ivec3 b = br_brickOf(u);
        if (b == s.lastCell) return false;
        s.lastCell = b;
        s.mapReads++;
        if (texelFetch(br_brickOccupancy, b, 0).r != 0u) return false;
        float B = float(br_p.brick.x);
        i = br_lastIndexInBox(vec3(b) * B, vec3(b + 1) * B, o, d, dt, i);
        s.leaps++;
        return true;
    }
#elif BR_METHOD == BR_METHOD_OCCUPANCY
    {
        ivec3 r = br_regionOf(u);
        if (r == s.lastCell) return false;
        s.lastCell = r;
        s.mapReads++;
        if (texelFetch(br_occupancy, r, 0).r != 0u) return false;
        i = br_lastIndexInBox(vec3(r) * R, vec3(r + 1) * R, o, d, dt, i);
        s.leaps++;
        return true;
    }
#else
    /* Distance maps, with the paper's improved resume: re-read the map only when a transparent
     * sample lands in a new region. */
    ivec3 r = br_regionOf(u);
    if (r == s.lastCell || !s.transparent) return false;
    s.lastCell = r;
    s.mapReads++;
#if BR_METHOD == BR_METHOD_CHEBYSHEV_ANISO
    int dist = int(br_octantDistance(s.octant, r));
#else
    int dist = int(texelFetch(br_distance, r, 0).r);
#endif
    if (dist == 0) return false;
    i = br_leap(r, dist, o, d, dt, i);
    s.leaps++;
    return true;
#endif
#endif
}

/* Whether the region holding u is empty for the current classification (statistics only). */
bool br_inEmptyRegion(vec3 u) { return texelFetch(br_occupancy, br_regionOf(u), 0).r == 0u; }
