brickray_library(residency
  SOURCES
    src/brick_pool.cpp
    src/gpu_volume.cpp
    src/residency_manager.cpp
  PUBLIC_DEPS brickray::bricking brickray::core)
