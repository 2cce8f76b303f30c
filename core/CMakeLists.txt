brickray_library(core
  SOURCES
    src/error.cpp
    src/atomic_file.cpp
    src/json_file.cpp
    src/version.cpp
    src/volume.cpp
    src/camera.cpp
    src/transfer_function.cpp
    src/image.cpp
    src/gl_context.cpp
    src/gl_objects.cpp
    src/shader.cpp
  PUBLIC_DEPS glm::glm PkgConfig::EPOXY
  PRIVATE_DEPS PkgConfig::EGL PkgConfig::OIIO nlohmann_json::nlohmann_json)
target_compile_definitions(brickray_core PRIVATE
  BRICKRAY_SOURCE_SHADER_DIR="${BRICKRAY_SHADER_DIR}"
  BRICKRAY_VERSION="${PROJECT_VERSION}")
# The shared C++/GLSL layout header lives with the shaders; C++ includes it as <br_shared.h>.
target_include_directories(brickray_core PUBLIC ${BRICKRAY_SHADER_DIR})
