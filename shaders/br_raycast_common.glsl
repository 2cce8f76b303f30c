/* br_raycast_common.glsl: ray set-up, transfer-function lookup and compositing, shared by
 * every ray-casting variant. The CPU reference renderer (raycast/src/reference_renderer.cpp)
 * mirrors each function here in double precision; keep the two in step. */
#ifndef BR_SHARED_H
#error "br_raycast_common.glsl needs br_shared.h included first"
#endif

layout(std140, binding = BR_BIND_PARAMS) uniform BrParamsBlock { BrRenderParams br_p; };
layout(std430, binding = BR_BIND_TF) readonly buffer BrTfBlock { vec4 br_tf[]; };
layout(std430, binding = BR_BIND_STATS) buffer BrStatsBlock { uint br_stats[]; };
layout(rgba32f, binding = BR_IMAGE_OUTPUT) uniform writeonly image2D br_output;

/* World distance from the eye to the ray's origin o: the jitter of its first sample (0 without
 * jitter). Samples lie at t_i = i * dt from o, that is br_rayStart + i * dt from the eye; levels of
 * detail are chosen by the distance from the eye. */
float br_rayStart = 0.0;

/* World direction of the ray through the centre of pixel `pix` (row 0 at the top). */
vec3 br_rayDirection(ivec2 pix) {
    vec2 size = vec2(br_p.imageSize.xy);
    float tanHalf = br_p.camForward.w, aspect = br_p.camRight.w;
    float x = (2.0 * (float(pix.x) + 0.5) / size.x - 1.0) * tanHalf * aspect;
    float y = (1.0 - 2.0 * (float(pix.y) + 0.5) / size.y) * tanHalf;
    return normalize(br_p.camForward.xyz + x * br_p.camRight.xyz + y * br_p.camUp.xyz);
}

/* Parametric interval of the ray o + t d inside the box [lo, hi]. An axis the ray runs
 * parallel to (d == 0, an infinite inverse) is a test of the origin instead of a division. */
bool br_intersectBox(vec3 o, vec3 d, vec3 lo, vec3 hi, out float tEnter, out float tExit) {
    tEnter = -3.0e38;
    tExit = 3.0e38;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return false;
            continue;
        }
        float inv = 1.0 / d[a];
        float t0 = (lo[a] - o[a]) * inv, t1 = (hi[a] - o[a]) * inv;
        tEnter = max(tEnter, min(t0, t1));
        tExit = min(tExit, max(t0, t1));
    }
    return tExit >= max(tEnter, 0.0);
}

/* The first and last lattice indices i (t_i = i * dt) inside [tEnter, tExit], t_i >= 0. */
ivec2 br_latticeRange(float tEnter, float tExit, float dt) {
    return ivec2(max(0, int(ceil(tEnter / dt))), int(floor(tExit / dt)));
}

/* Colour and opacity of a normalised sample value: linear interpolation in the table, whose
 * alpha the host has already corrected for the step. */
vec4 br_classify(float n) {
    float c = clamp(n * br_p.tfMap.x + br_p.tfMap.y, 0.0, 1.0);
    int last = int(br_p.tfMap.z) - 1;
    float x = c * float(last);
    int i = min(int(x), last - 1);
    return mix(br_tf[i], br_tf[i + 1], x - float(i));
}

#if BR_TF2D
layout(std430, binding = BR_BIND_TF2D) readonly buffer BrTf2dBlock { vec4 br_tf2d[]; };

/* Colour and opacity of a normalised sample with gradient magnitude gradLen (normalised units
 * per voxel): bilinear interpolation of 4 table entries with float weights (not a filtered
 * texture, whose 8-bit weights the reference could not mirror). */
vec4 br_classify2D(float n, float gradLen) {
    float x = clamp(n * br_p.tfMap.x + br_p.tfMap.y, 0.0, 1.0) * float(BR_TF2D_VALUES - 1);
    float y = clamp(gradLen * br_p.tfMap.w, 0.0, 1.0) * float(BR_TF2D_GRADIENTS - 1);
    int i = min(int(x), BR_TF2D_VALUES - 2), j = min(int(y), BR_TF2D_GRADIENTS - 2);
    int row0 = j * BR_TF2D_VALUES + i, row1 = row0 + BR_TF2D_VALUES;
    float fx = x - float(i);
    vec4 lo = mix(br_tf2d[row0], br_tf2d[row0 + 1], fx), hi = mix(br_tf2d[row1], br_tf2d[row1 + 1], fx);
    return mix(lo, hi, y - float(j));
}
#endif

#if BR_PREINT
layout(std430, binding = BR_BIND_PREINT) readonly buffer BrPreintBlock { vec4 br_preint[]; };

/* Straight colour and opacity of the segment from normalised sample `front` to `back`: bilinear
 * interpolation of the pre-integrated table (associated colour, entry (i, j) at j * N + i) with
 * float weights, then the colour divided by the opacity, so that shading and compositing treat
 * it as br_classify's. */
vec4 br_classifySegment(float front, float back) {
    int n = int(br_p.tfMap.z);
    float last = float(n - 1);
    float x = clamp(front * br_p.tfMap.x + br_p.tfMap.y, 0.0, 1.0) * last;
    float y = clamp(back * br_p.tfMap.x + br_p.tfMap.y, 0.0, 1.0) * last;
    int i = min(int(x), n - 2), j = min(int(y), n - 2);
    int row0 = j * n + i, row1 = row0 + n;
    float fx = x - float(i);
    vec4 lo = mix(br_preint[row0], br_preint[row0 + 1], fx), hi = mix(br_preint[row1], br_preint[row1 + 1], fx);
    vec4 s = mix(lo, hi, y - float(j));
    return vec4(s.a > 0.0 ? s.rgb / s.a : vec3(0.0), s.a);
}
#endif

/* Trilinear blend of the 8 corner values c[k], k = x + 2y + 4z, at fraction f. */
float br_trilinear(float c[8], vec3 f) {
    float x00 = mix(c[0], c[1], f.x), x10 = mix(c[2], c[3], f.x);
    float x01 = mix(c[4], c[5], f.x), x11 = mix(c[6], c[7], f.x);
    return mix(mix(x00, x10, f.y), mix(x01, x11, f.y), f.z);
}

/* Front-to-back "over" with premultiplied accumulation. */
void br_composite(inout vec4 acc, vec4 s) {
    float w = (1.0 - acc.a) * s.a;
    acc.rgb += w * s.rgb;
    acc.a += w;
}

uint br_statLane() {
    return (gl_WorkGroupID.x + gl_WorkGroupID.y * 7u) % uint(BR_STAT_LANES);
}

void br_addStat(int counter, uint value) {
    if (value != 0u) atomicAdd(br_stats[counter * BR_STAT_LANES + int(br_statLane())], value);
}
