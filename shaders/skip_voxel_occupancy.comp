/* skip_voxel_occupancy.comp: the paper's own occupancy test, kept for comparison: a region is
 * occupied iff some voxel of its footprint (the region plus the one-voxel border) has alpha > 0.
 * It reads every voxel through the page table, so a rebuild costs a pass over the volume, and it
 * misses values that only interpolation between voxels produces (band-pass interfaces).
 * A region coarser than a brick reads across bricks: br_voxel enters each in turn. */
#include "br_shared.h"
#include "br_raycast_common.glsl"

layout(local_size_x = BR_SKIP_CELL_GROUP, local_size_y = BR_SKIP_CELL_GROUP, local_size_z = BR_SKIP_CELL_GROUP) in;

#include "br_volume_bricked.glsl"

layout(r8ui, binding = BR_IMAGE_MAP_OUT) uniform writeonly uimage3D br_voxelOccupancy;
uniform ivec4 br_rgrid; /* xyz: regions per axis; w: region size */

/* Whether voxel v makes its region occupied. A brick with no data on the GPU (missing: not yet
 * streamed in) may hold anything, so it counts as occupied: rays then go in, find it missing and
 * ask for it. (Counting it empty skipped every brick of a streamed view before its first load.) */
bool br_voxelOccupied(inout BrCursor c, ivec3 v) {
    ivec3 b = v / br_p.brick.x;
    if (b != c.brick) br_enterBrick(c, b);
    float n;
    if (c.kind == BR_PAGE_CONSTANT)
        n = c.constant;
    else if (c.kind != BR_PAGE_RESIDENT)
        return true;
    else
        n = texelFetch(br_atlas, ivec3(c.slotTexel) + v - b * br_p.brick.x, 0).r;
    return !isnan(n) && br_classify(n).a > 0.0;
}

void main() {
    ivec3 r = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(r, br_rgrid.xyz))) return;
    ivec3 lo = max(r * br_rgrid.w - 1, ivec3(0));
    ivec3 hi = min(r * br_rgrid.w + br_rgrid.w, br_p.volumeDims.xyz - 1);
    BrCursor c = br_beginRay();
    uint occupied = 0u;
    for (int z = lo.z; z <= hi.z && occupied == 0u; ++z)
        for (int y = lo.y; y <= hi.y && occupied == 0u; ++y)
            for (int x = lo.x; x <= hi.x; ++x) {
                if (br_voxelOccupied(c, ivec3(x, y, z))) {
                    occupied = 1u;
                    break;
                }
            }
    imageStore(br_voxelOccupancy, r, uvec4(occupied));
}
