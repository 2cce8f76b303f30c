/* test_params_roundtrip.comp: copies the frame's uniform block into a storage buffer, so that a
 * test can check that C++ and GLSL agree on every offset of BrRenderParams. */
#include "br_shared.h"

layout(local_size_x = 1) in;
layout(std140, binding = BR_BIND_PARAMS) uniform BrParamsBlock { BrRenderParams br_p; };
layout(std430, binding = BR_BIND_DEBUG) buffer BrDebugBlock {
    BrRenderParams br_copy;
    uvec4 br_constants; /* x: BR_PAGE_RESIDENT << BR_PAGE_KIND_SHIFT, y: BR_STAT_LANES */
};

void main() {
    br_copy = br_p;
    br_constants = uvec4(BR_PAGE_RESIDENT << BR_PAGE_KIND_SHIFT, uint(BR_STAT_LANES), 0u, 0u);
}
