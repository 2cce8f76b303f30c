/* skip_occupancy.comp: region occupancy from region min/max, one invocation per region.
 * DVR: occupied iff alpha > 0 anywhere in the table range [min, max] maps to, answered in O(1)
 * by a prefix sum of (alpha > 0). Iso: occupied iff min <= iso <= max. 2D transfer function:
 * occupied iff alpha > 0 anywhere in [cmin, cmax] x [0, gBound], by a summed-area table, where
 * gBound bounds the tetrahedron gradient of any sample in the region: each component is a sum
 * of two samples minus a sum of two over 4h, all within the region's footprint, so
 * |g| <= sqrt(3) (max - min) / (2h). Mirrors occupancyFromMinMax(), occupancyFromMinMax2D()
 * and occupancyForIso() in raycast/src/skip_maps.cpp. */
#include "br_shared.h"

layout(local_size_x = BR_SKIP_CELL_GROUP, local_size_y = BR_SKIP_CELL_GROUP, local_size_z = BR_SKIP_CELL_GROUP) in;

layout(binding = BR_UNIT_MINMAX) uniform sampler3D br_minMax; /* RG32F, data units */
layout(r8ui, binding = BR_IMAGE_MAP_OUT) uniform writeonly uimage3D br_occupancy;
layout(std430, binding = BR_BIND_ALPHA_PREFIX) readonly buffer BrPrefix { uint br_prefix[]; };

uniform ivec4 br_grid;  /* xyz: regions per axis; w: BR_OCCUPANCY_TABLE, _ISO or _TABLE2D */
/* x, y: c = v * x + y; z: table size (values); w: iso value (data units), or (2D) the gradient
 * coordinate of the bound per data unit of (max - min): sqrt(3) / (2h) / gradientMax */
uniform vec4 br_map;

/* The table index range [a, b] of values [lo, hi], widened by BR_OCCUPANCY_MARGIN entries. */
ivec2 br_indexRange(float lo, float hi, float last) {
    float a = floor(clamp(lo, 0.0, 1.0) * last - BR_OCCUPANCY_MARGIN);
    float b = ceil(clamp(hi, 0.0, 1.0) * last + BR_OCCUPANCY_MARGIN);
    return ivec2(clamp(int(a), 0, int(last)), clamp(int(b), 0, int(last)));
}

uint br_occupied1D(vec2 mm) {
    ivec2 r = br_indexRange(mm.x * br_map.x + br_map.y, mm.y * br_map.x + br_map.y, br_map.z - 1.0);
    return br_prefix[r.y + 1] - br_prefix[r.x] > 0u ? 1u : 0u;
}

uint br_occupied2D(vec2 mm) {
    ivec2 v = br_indexRange(mm.x * br_map.x + br_map.y, mm.y * br_map.x + br_map.y, float(BR_TF2D_VALUES - 1));
    int g = br_indexRange(0.0, (mm.y - mm.x) * br_map.w, float(BR_TF2D_GRADIENTS - 1)).y;
    int w = BR_TF2D_VALUES + 1, top = (g + 1) * w;
    uint count = br_prefix[top + v.y + 1] - br_prefix[top + v.x] - br_prefix[v.y + 1] + br_prefix[v.x];
    return count > 0u ? 1u : 0u;
}

void main() {
    ivec3 r = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(r, br_grid.xyz))) return;
    vec2 mm = texelFetch(br_minMax, r, 0).rg;
    uint occupied = 0u;
    if (mm.x <= mm.y) {
        if (br_grid.w == BR_OCCUPANCY_ISO) occupied = (mm.x <= br_map.w && br_map.w <= mm.y) ? 1u : 0u;
        else if (br_grid.w == BR_OCCUPANCY_TABLE2D) occupied = br_occupied2D(mm);
        else occupied = br_occupied1D(mm);
    }
    imageStore(br_occupancy, r, uvec4(occupied));
}
