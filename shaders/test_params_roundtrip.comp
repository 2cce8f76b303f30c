/* test_params_roundtrip.comp: copies the frame's uniform block into a storage buffer, so that a
 * test can check that C++ and GLSL agree on every offset of BrRenderParams, and writes constants
 * and helpers of br_shared.h as GLSL evaluates them. */
#include "br_shared.h"

layout(local_size_x = 1) in;
layout(std140, binding = BR_BIND_PARAMS) uniform BrParamsBlock { BrRenderParams br_p; };
layout(std430, binding = BR_BIND_DEBUG) buffer BrDebugBlock {
    BrRenderParams br_copy;
    /* x: BR_PAGE_RESIDENT << BR_PAGE_KIND_SHIFT, y: BR_STAT_LANES, z: the resident entry of slot
     * (5, 1023, 77), w: its slot decoded again, packed x + 1024 (y + 1024 z) */
    uvec4 br_constants;
    /* The real constants as GLSL sees them: the Blinn-Phong coefficients and exponent; the
     * headlight's up and right weights, the gradient offset and the occupancy margin; the
     * headlight of the basis forward -z, up +y, right +x (w: unused). */
    vec4 br_shading, br_facts, br_light;
};

void main() {
    br_copy = br_p;
    uint entry = br_encodeSlot(uvec3(5u, 1023u, 77u));
    uvec3 slot = br_entrySlot(entry);
    br_constants = uvec4(BR_PAGE_RESIDENT << BR_PAGE_KIND_SHIFT, uint(BR_STAT_LANES), entry,
                         slot.x + 1024u * (slot.y + 1024u * slot.z));
    br_shading = vec4(BR_SHADE_AMBIENT, BR_SHADE_DIFFUSE, BR_SHADE_SPECULAR, BR_SHADE_EXPONENT);
    br_facts = vec4(BR_HEADLIGHT_UP, BR_HEADLIGHT_RIGHT, BR_GRADIENT_OFFSET, BR_OCCUPANCY_MARGIN);
    br_light = vec4(br_headlight(vec3(0.0, 0.0, -1.0), vec3(0.0, 1.0, 0.0), vec3(1.0, 0.0, 0.0)), 0.0);
}
