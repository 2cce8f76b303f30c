#include <brickray/core/version.h>

namespace brickray {
const char* version() {
    return BRICKRAY_VERSION;
}
}  // namespace brickray
