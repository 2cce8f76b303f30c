/* skip_occupancy.comp: region occupancy from region min/max, one invocation per region.
 * DVR: occupied iff alpha > 0 anywhere in the table range [min, max] maps to, answered in O(1)
 * by a prefix sum of (alpha > 0). Iso: occupied iff min <= iso <= max. Mirrors
 * occupancyFromMinMax() and occupancyForIso() in raycast/src/skip_maps.cpp. */
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = 3) uniform sampler3D br_minMax; /* RG32F, data units (BR_UNIT_MINMAX) */
layout(r8ui, binding = 0) uniform writeonly uimage3D br_occupancy;
layout(std430, binding = 0) readonly buffer BrPrefix { uint br_prefix[]; };

uniform ivec4 br_grid;  /* xyz: regions per axis; w: mode (0 dvr, 1 iso) */
uniform vec4 br_map;    /* x, y: c = v * x + y; z: table size; w: iso value (data units) */

void main() {
    ivec3 r = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(r, br_grid.xyz))) return;
    vec2 mm = texelFetch(br_minMax, r, 0).rg;
    uint occupied = 0u;
    if (mm.x <= mm.y) {
        if (br_grid.w == 1) {
            occupied = (mm.x <= br_map.w && br_map.w <= mm.y) ? 1u : 0u;
        } else {
            /* The margin (a hundredth of an entry) covers float rounding against the sampler. */
            float last = br_map.z - 1.0;
            float lo = floor(clamp(mm.x * br_map.x + br_map.y, 0.0, 1.0) * last - 0.01);
            float hi = ceil(clamp(mm.y * br_map.x + br_map.y, 0.0, 1.0) * last + 0.01);
            int a = clamp(int(lo), 0, int(last)), b = clamp(int(hi), 0, int(last));
            occupied = br_prefix[b + 1] - br_prefix[a] > 0u ? 1u : 0u;
        }
    }
    imageStore(br_occupancy, r, uvec4(occupied));
}
