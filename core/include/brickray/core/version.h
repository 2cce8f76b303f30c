/// @file version.h
#pragma once

namespace brickray {
/// The project version, "MAJOR.MINOR.PATCH".
const char* version();
}  // namespace brickray
