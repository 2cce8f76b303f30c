/* raycast.comp: one invocation per pixel, front to back along one global sample lattice per
 * ray (t_i = i * dt from the eye, integer i). Modes: direct volume rendering, the first
 * isosurface crossing (refined, shaded, with depth), and maximum intensity projection.
 * BR_DENSE selects the dense-texture variant that tests use as the seam-free baseline;
 * otherwise the volume is bricked, the page table is read once per brick entered, and the
 * skip maps move i past empty space (br_skip.glsl). BR_PART: one part of a frame that several
 * processes render (distributed/): only the samples in the part's box are taken. */
#if BR_PROFILE
#extension GL_ARB_shader_clock : require
#endif
#include "br_shared.h"
#include "br_raycast_common.glsl"

layout(local_size_x = BR_RAYCAST_GROUP, local_size_y = BR_RAYCAST_GROUP) in;
layout(r32f, binding = BR_IMAGE_DEPTH) uniform writeonly image2D br_depth;

#if BR_DENSE
#include "br_volume_dense.glsl"
#else
#include "br_volume_bricked.glsl"
#endif

const float BR_INF = 1.0 / 0.0;

#if BR_PART
layout(r32f, binding = BR_IMAGE_PART_VALUE) uniform writeonly image2D br_partValue;
layout(rgba32f, binding = BR_IMAGE_RESUME) uniform readonly image2D br_resume;
layout(r32f, binding = BR_IMAGE_RESUME_DEPTH) uniform readonly image2D br_resumeDepth;

/* Whether this part takes the lattice sample at u: the half-open box [partLo, partHi). Parts
 * that tile space compute u with the same operations, so exactly one of them takes it. */
bool br_partOwns(vec3 u) {
    return all(greaterThanEqual(u, br_p.partLo.xyz)) && all(lessThan(u, br_p.partHi.xyz));
}

/* The indices of the ray's lattice range (over the whole box) that may lie in this part: the
 * ray's interval in the part's box clipped to the volume and widened a hundredth of a voxel,
 * then two samples either way against rounding. br_partOwns decides each one. */
ivec2 br_partRange(vec3 o, vec3 d, float dt, ivec2 range) {
    vec3 lo = max(br_p.partLo.xyz, vec3(0.0)) - 0.01;
    vec3 hi = min(br_p.partHi.xyz, br_p.boxDims.xyz) + 0.01;
    float tEnter, tExit;
    if (!br_intersectBox(o, d, lo, hi, tEnter, tExit)) return ivec2(0, -1);
    ivec2 r = br_latticeRange(tEnter, tExit, dt);
    return ivec2(max(range.x, r.x - 2), min(range.y, r.y + 2));
}
#endif

/* Tetrahedron gradient (4 samples at +-h on the corners of a tetrahedron), in box units, with
 * h = BR_GRADIENT_OFFSET voxels (modeParams.z): the samples stay within a region's one-voxel
 * border. With levels of detail h is half a voxel of the level the sample wants, so that level k
 * shades exactly as level k's own volume does (tests/test_lod.cpp); a level-0 offset is a sliver
 * of a coarse voxel, which takes the gradient of one trilinear cell instead of the level's. */
vec3 br_gradient(vec3 u) {
    float h = br_p.modeParams.z;
#if BR_LOD
    h *= float(1 << br_wantLevel);
#endif
    const vec3 k0 = vec3(1, -1, -1), k1 = vec3(-1, -1, 1), k2 = vec3(-1, 1, -1), k3 = vec3(1, 1, 1);
    float v0, v1, v2, v3;
    br_sampleAt(u + h * k0, v0);
    br_sampleAt(u + h * k1, v1);
    br_sampleAt(u + h * k2, v2);
    br_sampleAt(u + h * k3, v3);
    return (k0 * v0 + k1 * v1 + k2 * v2 + k3 * v3) / (4.0 * h);
}

/* Blinn-Phong of the box-unit gradient gBox, with the light given in world space (br_headlight(),
 * computed on the host, and the exponent BR_SHADE_EXPONENT in light.w); the normal faces the
 * viewer (a zero gradient faces it too). */
vec3 br_lit(vec3 gBox, vec3 dirWorld, vec3 albedo) {
    vec3 g = gBox * br_p.invSpacing.xyz;  /* world-space gradient */
    float len = length(g);
    vec3 n = len > 0.0 ? g / len : -dirWorld;
    if (dot(n, dirWorld) > 0.0) n = -n;
    vec3 l = br_p.light.xyz;
    vec3 h = normalize(l - dirWorld);
    float diffuse = max(dot(n, l), 0.0);
    float specular = pow(max(dot(n, h), 0.0), br_p.light.w);
    return albedo * (BR_SHADE_AMBIENT + BR_SHADE_DIFFUSE * diffuse) + vec3(BR_SHADE_SPECULAR * specular);
}

/* The isosurface's colour at u: br_lit of the gradient there, opaque. */
vec4 br_shade(vec3 u, vec3 dirWorld, vec3 albedo) {
    return vec4(br_lit(br_gradient(u), dirWorld, albedo), 1.0);
}

/* Bisection on f(t) = value(t) - iso between lattice samples tA (below/above) and tB. */
float br_refineCrossing(vec3 o, vec3 d, float tA, float tB, float fA) {
    for (int k = 0; k < BR_ISO_BISECTIONS; ++k) {
        float tM = 0.5 * (tA + tB), v;
        br_sampleAt(o + tM * d, v);
        float fM = v - br_p.modeParams.x;
        if ((fM < 0.0) == (fA < 0.0)) {
            tA = tM;
            fA = fM;
        } else {
            tB = tM;
        }
    }
    return 0.5 * (tA + tB);
}

#if BR_PROFILE
/* Ticks per phase of this invocation: the time since the last mark goes to `phase`. Lanes that
 * run in lock step (a SIMD group on llvmpipe, a warp) each count the group's time. */
uint br_phaseTicks[BR_STAT_PHASES];
uint br_lastTick;
void br_mark(int phase) {
    uint now = clock2x32ARB().x;
    br_phaseTicks[phase] += now - br_lastTick;
    br_lastTick = now;
}
#define BR_MARK(phase) br_mark(phase - BR_STAT_PHASE_SETUP)
#else
#define BR_MARK(phase)
#endif

#if BR_ADAPTIVE
layout(std430, binding = BR_BIND_ADAPTIVE) readonly buffer BrAdaptiveBlock { uint br_adaptivePrefix[]; };

/* The shift s of region r (adaptive_step.h, adaptiveShift): the largest s at which no table entry
 * its [min, max] reaches is over the limit of row s - 1; a region without values gets the most. */
int br_regionShift(ivec3 r) {
    vec2 mm = texelFetch(br_regionMinMax, r, 0).rg;
    if (!(mm.x <= mm.y)) return BR_ADAPTIVE_SHIFTS;
    int n = int(br_p.adaptive.z);
    float last = float(n - 1);
    float lo = floor(clamp(mm.x * br_p.adaptive.x + br_p.adaptive.y, 0.0, 1.0) * last - BR_OCCUPANCY_MARGIN);
    float hi = ceil(clamp(mm.y * br_p.adaptive.x + br_p.adaptive.y, 0.0, 1.0) * last + BR_OCCUPANCY_MARGIN);
    int a = clamp(int(lo), 0, n - 1), b = clamp(int(hi), 0, n - 1);
    for (int s = BR_ADAPTIVE_SHIFTS; s >= 1; --s) {
        int row = (s - 1) * (n + 1);
        if (br_adaptivePrefix[row + b + 1] - br_adaptivePrefix[row + a] == 0u) return s;
    }
    return 0;
}

/* The shift that lattice index i, at u in region r of shift regionShift, is taken with: 0 where
 * the sample wants a coarser level than 0 (the region's range bounds level-0 samples only). */
int br_indexShift(int i, float dt, int regionShift) {
#if BR_LOD
    if (regionShift > 0 && br_levelAt(float(i) * dt) != 0) return 0;
#endif
    return regionShift;
}
#endif

#if BR_PREINT
/* Pre-integration composites the segment (i - 1, i), so sample i may be skipped only where that
 * segment lies in empty space too: the skip is tested from the segment's front, lattice index
 * `front` (i - 1, or i for a ray's first sample, whose segment is its own value), and taken only
 * when it moves past i. Every segment between two samples of an empty box is then empty: the
 * box's regions overlap in their borders, so their value ranges join into one interval the
 * table maps to zero (br_skip.glsl), and the table's entries there are differences of equal
 * prefix sums (preintegrate.comp). */
bool br_trySkipSegment(inout BrSkip s, vec3 o, vec3 d, float dt, int front, inout int i) {
    int j = front;
    uint leaps = s.leaps;
    if (!br_trySkip(s, o, d, dt, o + (float(front) * dt) * d, j, -BR_INF)) return false;
    if (j < i) {
        s.leaps = leaps;
        return false;
    }
    i = j;
    return true;
}
#endif

void main() {
#if BR_PROFILE
    for (int k = 0; k < BR_STAT_PHASES; ++k) br_phaseTicks[k] = 0u;
    br_lastTick = clock2x32ARB().x;
#endif
    ivec2 pix = ivec2(gl_GlobalInvocationID.xy);
#if BR_PART
    /* A part may draw a band of rows, [partLo.w, partHi.w): the dispatch covers the band. */
    pix.y += int(br_p.partLo.w);
    if (pix.y >= int(br_p.partHi.w)) return;
#endif
    if (pix.x >= br_p.imageSize.x || pix.y >= br_p.imageSize.y) return;
    vec3 dirWorld = br_rayDirection(pix);
    vec3 d = dirWorld * br_p.invSpacing.xyz; /* box units per unit of world t */
    float dt = br_p.eyeBox.w;
    /* With jitter the lattice starts a fraction of a step from the eye: o moves along the ray, and
     * every method then walks the same shifted lattice (t from o; depth from the eye below). */
    vec3 o = br_p.eyeBox.xyz;
    if (br_p.imageSize.w != 0) {
        br_rayStart = br_jitter(uint(pix.x), uint(pix.y), uint(br_p.imageSize.w - 1)) * dt;
        o += br_rayStart * d;
    }
    vec4 acc = vec4(0.0);
    float depth = BR_INF, mipMax = -BR_INF, mipT = BR_INF;
    /* A resumed ray whose depth the parts in front set keeps it as they wrote it. */
    bool depthResumed = false;
    float resumedDepth = BR_INF;
#if BR_PART
    if ((br_p.skip.w & BR_FLAG_RESUME) != 0) {
        acc = imageLoad(br_resume, pix);
        resumedDepth = imageLoad(br_resumeDepth, pix).r;
        depthResumed = resumedDepth < BR_INF;
        if (depthResumed) depth = 0.0; /* any finite value: the first visible sample is behind us */
    }
#endif
    uint samples = 0u, samplesEmpty = 0u, hit = 0u;
    float tEnter, tExit;
    BrCursor cursor = br_beginRay();
    BrSkip skip = br_beginSkip(d);
    if (br_intersectBox(o, d, vec3(0.0), br_p.boxDims.xyz, tEnter, tExit)) {
        hit = 1u;
        ivec2 range = br_latticeRange(tEnter, tExit, dt), loop = range;
#if BR_PART
        /* The ray is counted once, by the part that holds its first sample. */
        hit = br_partOwns(o + (float(range.x) * dt) * d) ? 1u : 0u;
        loop = br_partRange(o, d, dt, range);
        if (acc.a >= br_p.boxDims.w) loop.y = loop.x - 1; /* terminated in front of this part */
#endif
        bool havePrev = false;
        float prev = 0.0;
        /* The lattice index of the isosurface's crossing: refined and shaded after the loop, so
         * that llvmpipe, which runs both sides of a branch under a mask, does not pay for the
         * bisection and the gradient on every step of every ray. */
        int crossing = -1;
        BR_MARK(BR_STAT_PHASE_SETUP);
#if BR_ADAPTIVE
        ivec3 adaptiveRegion = ivec3(-1);
        int adaptiveShift = 0;
#endif
        for (int i = loop.x; i <= loop.y; ++i) {
            /* What the last iteration did after its sample: classification, compositing. */
            BR_MARK(BR_STAT_PHASE_CLASSIFY);
            vec3 u = o + (float(i) * dt) * d;
#if BR_PART
            if (!br_partOwns(u)) {
                havePrev = false;
                continue;
            }
#endif
#if BR_PREINT
            bool skipped = br_trySkipSegment(skip, o, d, dt, max(i - 1, range.x), i);
#else
            bool skipped = br_trySkip(skip, o, d, dt, u, i, mipMax);
#endif
            BR_MARK(BR_STAT_PHASE_SKIP);
            if (skipped) {
                havePrev = false;
                continue;
            }
#if BR_ADAPTIVE
            /* Sample i is taken iff i is a multiple of 2^s, s its region's shift: a function of i
             * alone, so that skipping (which only passes samples of opacity 0) and parts (which
             * split the samples) change nothing. Between multiples inside one region (indices of
             * one region are an interval along a ray, u being monotone per axis), jump. */
            ivec3 region = br_regionOf(u);
            if (region != adaptiveRegion) {
                adaptiveRegion = region;
                adaptiveShift = br_regionShift(region);
            }
            int shift = br_indexShift(i, dt, adaptiveShift);
            int mask = (1 << shift) - 1;
            if ((i & mask) != 0) {
                int next = (i | mask) + 1;
                if (br_regionOf(o + (float(next) * dt) * d) == region && br_indexShift(next, dt, adaptiveShift) == shift)
                    i = next - 1;
                continue;
            }
#endif
            float n;
            bool sampled = br_sampleVolume(cursor, o, d, dt, u, i, n);
            BR_MARK(BR_STAT_PHASE_SAMPLE);
            if (!sampled) {
                havePrev = false;
                continue;
            }
            ++samples;
#if BR_COUNT_EMPTY
            if (br_inEmptyRegion(u)) ++samplesEmpty;
#endif
            if (isnan(n)) { /* NaN voxels are transparent */
                /* and end an iso pair or a pre-integrated segment, as a re-read after a skip
                 * ends it: what follows starts at its own value */
                havePrev = false;
                continue;
            }
#if BR_MODE == BR_MODE_MIP
            if (n > mipMax) {
                mipMax = n;
                mipT = float(i) * dt;
            }
#elif BR_MODE == BR_MODE_ISO
            {
                /* After a skip, the sample just before this one is what method none compares
                 * with; take it so that crossing detection sees exactly the same pairs. */
                if (!havePrev && i > range.x)
                    havePrev = br_sampleLattice(o, d, dt, i - 1, prev) && !isnan(prev);
                float iso = br_p.modeParams.x;
                if (havePrev && (prev < iso) != (n < iso)) {
                    crossing = i;
                    break;
                }
                prev = n;
                havePrev = true;
            }
#else
#if BR_TF2D
            /* Box-unit gradient: the 2D table is over data units per voxel, whatever the spacing. */
            vec3 g = br_gradient(u);
            vec4 s = br_classify2D(n, length(g));
#elif BR_PREINT
            /* The segment from the previous lattice sample; after a skip or an unsampled step that
             * sample is re-read as method none took it, and a ray's first sample is its own front. */
            if (!havePrev && i > range.x)
                havePrev = br_sampleLattice(o, d, dt, i - 1, prev) && !isnan(prev);
            vec4 s = br_classifySegment(havePrev ? prev : n, n);
            prev = n;
            havePrev = true;
#else
            vec4 s = br_classify(n);
#endif
#if BR_ADAPTIVE
            if (shift > 0) s.a = 1.0 - pow(1.0 - s.a, float(1 << shift));
#endif
            /* Shaded DVR: only visible samples pay the gradient's four fetches. */
            if (s.a > 0.0 && (br_p.skip.w & BR_FLAG_SHADE) != 0) {
#if !BR_TF2D
                vec3 g = br_gradient(u);
#endif
                s.rgb = br_lit(g, dirWorld, s.rgb);
            }
            skip.transparent = s.a == 0.0;
            if (s.a > 0.0 && depth == BR_INF) depth = float(i) * dt;
            br_composite(acc, s);
            if (acc.a >= br_p.boxDims.w) break;
#if BR_ADAPTIVE
            /* On to the next multiple at once where it is in the same region (the check above
             * takes over where it is not). */
            if (shift > 0) {
                int next = i + (1 << shift);
                if (br_regionOf(o + (float(next) * dt) * d) == region && br_indexShift(next, dt, adaptiveShift) == shift)
                    i = next - 1;
            }
#endif
#endif
        }
#if BR_MODE == BR_MODE_ISO
        if (crossing >= 0) {
            /* br_wantLevel is still the crossing sample's: the loop broke right after it. */
            float iso = br_p.modeParams.x;
            float t = br_refineCrossing(o, d, float(crossing - 1) * dt, float(crossing) * dt,
                                        prev - iso);
            acc = br_shade(o + t * d, dirWorld, br_classify(iso).rgb);
            depth = t;
        }
#endif
        br_addStat(BR_STAT_BRICKS_ENTERED, br_cursorBricks(cursor));
        br_addStat(BR_STAT_COARSER, br_cursorCoarser(cursor));
    }
#if BR_MODE == BR_MODE_MIP
    if (mipMax > -BR_INF) {
        vec4 s = br_classify(mipMax);
        acc = vec4(s.rgb * s.a, s.a);
        depth = mipT;
    }
#endif
    imageStore(br_output, pix, acc);
    imageStore(br_depth, pix, vec4(depthResumed ? resumedDepth : br_rayStart + depth));
#if BR_PART && BR_MODE == BR_MODE_MIP
    imageStore(br_partValue, pix, vec4(mipMax));
#endif
    br_addStat(BR_STAT_SAMPLES, samples);
    br_addStat(BR_STAT_SAMPLES_EMPTY, samplesEmpty);
    br_addStat(BR_STAT_RAYS_HIT, hit);
    br_addStat(BR_STAT_MAP_READS, skip.mapReads);
    br_addStat(BR_STAT_LEAPS, skip.leaps);
#if BR_PROFILE
    BR_MARK(BR_STAT_PHASE_END);
    for (int k = 0; k < BR_STAT_PHASES; ++k)
        br_addStat(BR_STAT_PHASE_SETUP + k, br_phaseTicks[k] >> BR_PROFILE_SHIFT);
#endif
}
