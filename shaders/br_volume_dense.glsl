/* br_volume_dense.glsl: the whole volume in one 3D texture (the seam-free baseline of the
 * tests). It has no page table and no skip maps: every method samples every lattice point. */
#ifndef BR_SHARED_H
#error "br_volume_dense.glsl needs br_shared.h included first"
#endif

layout(binding = BR_UNIT_ATLAS) uniform sampler3D br_volume;

struct BrCursor {
    uint unused;
};
struct BrSkip {
    bool transparent;
    uint mapReads, leaps;
};

BrCursor br_beginRay() { return BrCursor(0u); }
uint br_cursorBricks(BrCursor c) { return 0u; }
uint br_cursorCoarser(BrCursor c) { return 0u; }
BrSkip br_beginSkip(vec3 d) { return BrSkip(true, 0u, 0u); }
bool br_trySkip(inout BrSkip s, vec3 o, vec3 d, float dt, vec3 u, inout int i, float mipMax) { return false; }
bool br_inEmptyRegion(vec3 u) { return false; }

float br_sampleDense(vec3 u) {
#if BR_INTERP == BR_INTERP_NEAREST
    ivec3 v = clamp(ivec3(floor(u)), ivec3(0), br_p.volumeDims.xyz - 1);
    return texelFetch(br_volume, v, 0).r;
#elif BR_INTERP == BR_INTERP_LINEAR_EXACT
    {
        /* Clamp-to-edge by hand, as the apron does in the bricked variant. */
        vec3 p = u - 0.5;
        ivec3 v0 = ivec3(floor(p));
        vec3 f = p - vec3(v0);
        ivec3 hi = br_p.volumeDims.xyz - 1;
        float c[8];
        for (int k = 0; k < 8; ++k)
            c[k] = texelFetch(br_volume, clamp(v0 + ivec3(k & 1, (k >> 1) & 1, k >> 2), ivec3(0), hi), 0).r;
        return br_trilinear(c, f);
    }
#else
    return textureLod(br_volume, u / br_p.boxDims.xyz, 0.0).r;
#endif
}

bool br_sampleVolume(inout BrCursor cursor, vec3 o, vec3 d, float dt, vec3 u, inout int i, out float n) {
    n = br_sampleDense(u);
    return true;
}

bool br_sampleAt(vec3 u, out float n) {
    n = br_sampleDense(clamp(u, vec3(0.0), br_p.boxDims.xyz));
    return true;
}

bool br_sampleLattice(vec3 o, vec3 d, float dt, int i, out float n) { return br_sampleAt(o + (float(i) * dt) * d, n); }
