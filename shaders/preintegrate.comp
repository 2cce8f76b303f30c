/* preintegrate.comp: the pre-integrated classification table (Engel, Kraus and Ertl 2001) from
 * the 1D table, with integral functions (Lum, Wilson and Ma 2004): the N x N table is differences
 * of two 1D prefix sums, so the build is O(N) + O(N^2) instead of an integral per entry. The
 * model and the layout are in br_shared.h ("Pre-integrated classification"); the double oracle
 * is raycast/src/preintegration.cpp.
 * BR_PREINT_PASS 0: one invocation sums the prefixes in order, in double. In order because a
 * run of zero-extinction entries must leave the sum bit for bit unchanged: the entries of a value
 * range the skip maps call empty then have exactly zero opacity (a tree-shaped parallel scan
 * groups the terms differently at the two ends of the run). Double because an entry is a
 * difference of sums that grow to sigma * N, divided by the span, as small as one entry.
 * BR_PREINT_PASS 1: one invocation per table entry. */
#include "br_shared.h"

#if BR_PREINT_PASS == 0
layout(local_size_x = 1) in;
#else
layout(local_size_x = BR_PREINT_GROUP, local_size_y = BR_PREINT_GROUP) in;
#endif

layout(std430, binding = BR_BIND_TF) readonly buffer BrTfBlock { vec4 br_tf[]; };
layout(std430, binding = BR_BIND_PREINT_PREFIX) buffer BrPrefixBlock { dvec4 br_prefix[]; };
layout(std430, binding = BR_BIND_PREINT) writeonly buffer BrPreintBlock { vec4 br_preint[]; };

uniform vec4 br_build; /* x: step (voxels); y: table size N */

/* -ln(1 - a) per voxel, capped where a = 1; the series below BR_PREINT_SERIES (8 terms). */
float br_extinctionPerVoxel(float a) {
    if (a >= 1.0) return float(BR_PREINT_MAX_EXTINCTION);
    if (a < float(BR_PREINT_SERIES)) {
        float s = 1.0 / 8.0;
        for (int k = 7; k >= 1; --k) s = 1.0 / float(k) + a * s;
        return a * s;
    }
    return min(-log(1.0 - a), float(BR_PREINT_MAX_EXTINCTION));
}

/* sigma_k, the extinction of entry k per step, in double. */
double br_sigma(int k) { return double(br_build.x) * double(br_extinctionPerVoxel(br_tf[k].a)); }

/* 1 - exp(-x): below BR_PREINT_SERIES the nested series x (1 - x/2 (1 - x/3 (... (1 - x/7))))
 * in double, else float exp. */
float br_oneMinusExp(double x) {
    if (x < double(BR_PREINT_SERIES)) {
        double s = 1.0;
        for (int k = 7; k >= 2; --k) s = 1.0 - x / double(k) * s;
        return float(x * s);
    }
    return 1.0 - exp(-float(x));
}

void main() {
    int n = int(br_build.y);
#if BR_PREINT_PASS == 0
    dvec4 sum = dvec4(0.0);
    double sigma = br_sigma(0);
    dvec4 weighted = dvec4(sigma, sigma * dvec3(br_tf[0].rgb));
    br_prefix[0] = sum;
    for (int k = 1; k < n; ++k) {
        double next = br_sigma(k);
        dvec4 nextWeighted = dvec4(next, next * dvec3(br_tf[k].rgb));
        sum += 0.5 * (weighted + nextWeighted);
        br_prefix[k] = sum;
        weighted = nextWeighted;
    }
#else
    ivec2 e = ivec2(gl_GlobalInvocationID.xy); /* x: front entry i, y: back entry j */
    if (e.x >= n || e.y >= n) return;
    vec4 entry;
    if (e.x == e.y) {
        /* The diagonal is the classic classification: 1 - exp(-sigma) = 1 - (1 - a)^step. */
        float alpha = br_oneMinusExp(br_sigma(e.x));
        entry = vec4(alpha * br_tf[e.x].rgb, alpha);
    } else {
        dvec4 diff = br_prefix[e.y] - br_prefix[e.x];
        float alpha = br_oneMinusExp(diff.x / double(e.y - e.x));
        entry = diff.x != 0.0 ? vec4(alpha * vec3(diff.yzw / diff.x), alpha) : vec4(0.0);
    }
    br_preint[e.y * n + e.x] = entry;
#endif
}
