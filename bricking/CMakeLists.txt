# Source lists live in two files so that the readers and the file format can grow apart.
include(${CMAKE_CURRENT_SOURCE_DIR}/readers.cmake)  # BRICKRAY_READER_SOURCES, BRICKRAY_READER_DEPS
include(${CMAKE_CURRENT_SOURCE_DIR}/format.cmake)   # BRICKRAY_FORMAT_SOURCES, BRICKRAY_FORMAT_DEPS

brickray_library(bricking
  SOURCES
    src/generators.cpp
    src/generator_shapes.cpp
    src/generator_rock.cpp
    src/brick_layout.cpp
    src/bricker.cpp
    src/region_minmax.cpp
    ${BRICKRAY_READER_SOURCES}
    ${BRICKRAY_FORMAT_SOURCES}
  PUBLIC_DEPS brickray::core
  PRIVATE_DEPS ${BRICKRAY_READER_DEPS} ${BRICKRAY_FORMAT_DEPS})
