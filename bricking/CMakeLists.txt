brickray_library(bricking
  SOURCES
    src/generators.cpp
    src/brick_layout.cpp
    src/bricker.cpp
  PUBLIC_DEPS brickray::core)
