/* test_page_lookup.comp: reads page-table entries through the ray caster's own br_pageLookup
 * (directory, then block atlas) at page coordinates a test chooses, one invocation each, so that
 * every entry the shader sees can be compared with the host mirror. */
#include "br_shared.h"
#include "br_raycast_common.glsl"

layout(local_size_x = 64) in;

#include "br_volume_bricked.glsl"

layout(std430, binding = BR_BIND_DEBUG) buffer BrLookupBlock {
    uint br_lookupCount;
    uint br_pad0, br_pad1, br_pad2;
    uvec4 br_lookup[]; /* in: xyz stacked page coordinates; out: w = the entry */
};

void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= br_lookupCount) return;
    br_lookup[k].w = br_pageLookup(ivec3(br_lookup[k].xyz));
}
