brickray_library(raycast
  SOURCES
    src/render_settings.cpp
    src/gpu_raycaster.cpp
    src/reference_renderer.cpp
    src/skip_maps.cpp
    src/gpu_skip_maps.cpp
    src/transfer_function_2d.cpp
    src/streaming_render.cpp
    src/preintegration.cpp
    src/adaptive_step.cpp
    src/gpu_preintegration.cpp
  PUBLIC_DEPS brickray::residency brickray::bricking brickray::core
  PRIVATE_DEPS Threads::Threads nlohmann_json::nlohmann_json)
