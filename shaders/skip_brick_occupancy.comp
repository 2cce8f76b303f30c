/* skip_brick_occupancy.comp: a brick is occupied iff any region it overlaps is (the "bricks"
 * method: skipping at page-table granularity): its (B/R)^3 regions when R <= B, the one region
 * holding it when R > B. One invocation per brick. */
#include "br_shared.h"

layout(local_size_x = BR_SKIP_CELL_GROUP, local_size_y = BR_SKIP_CELL_GROUP, local_size_z = BR_SKIP_CELL_GROUP) in;

layout(r8ui, binding = BR_IMAGE_MAP_IN) uniform readonly uimage3D br_regions;
layout(r8ui, binding = BR_IMAGE_MAP_OUT) uniform writeonly uimage3D br_bricks;

uniform ivec4 br_grid;   /* xyz: bricks per axis; w: regions per brick edge (1 when R >= B) */
uniform ivec4 br_rgrid;  /* xyz: regions per axis; w: bricks per region edge (1 when R <= B) */

void main() {
    ivec3 b = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(b, br_grid.xyz))) return;
    int k = br_grid.w;
    ivec3 lo = b * k / br_rgrid.w, hi = min(lo + k, br_rgrid.xyz);
    uint occupied = 0u;
    for (int z = lo.z; z < hi.z && occupied == 0u; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) occupied |= imageLoad(br_regions, ivec3(x, y, z)).r;
    imageStore(br_bricks, b, uvec4(occupied != 0u ? 1u : 0u));
}
