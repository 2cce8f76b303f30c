brickray_library(residency
  SOURCES
    src/brick_pool.cpp
    src/page_directory.cpp
    src/page_table.cpp
    src/gpu_volume.cpp
    src/level_table.cpp
    src/residency_manager.cpp
    src/brick_loader.cpp
    src/host_cache.cpp
    src/pool_plan.cpp
  PUBLIC_DEPS brickray::bricking brickray::core)
