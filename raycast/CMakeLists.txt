brickray_library(raycast
  SOURCES
    src/render_settings.cpp
    src/gpu_raycaster.cpp
    src/reference_renderer.cpp
  PUBLIC_DEPS brickray::residency brickray::bricking brickray::core
  PRIVATE_DEPS Threads::Threads)
