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

# HDF5 input (plain datasets, Imaris, BigDataViewer) is optional: without libhdf5 the build still
# passes, and openVolumeSource() says that an HDF5 file needs a build with it. GLOBAL: tests/
# asks for the target to build test_hdf5.
option(BRICKRAY_WITH_HDF5 "Read HDF5 files (Imaris, BigDataViewer...) where libhdf5 is found" ON)
# Not in the fuzz build: libhdf5 is a system library, neither instrumented nor hardened against
# malformed files, so libFuzzer, which finds the 8-byte signature open.cpp compares, would only
# report libhdf5's own crashes; its harnesses then meet the "needs a build with libhdf5" error.
if(BRICKRAY_WITH_HDF5 AND NOT BRICKRAY_FUZZ)
  pkg_search_module(BRICKRAY_HDF5 QUIET IMPORTED_TARGET GLOBAL hdf5-serial hdf5)
endif()
if(TARGET PkgConfig::BRICKRAY_HDF5)
  message(STATUS "HDF5 reader: libhdf5 ${BRICKRAY_HDF5_VERSION}")
  target_sources(brickray_bricking PRIVATE src/readers/hdf5.cpp src/readers/bdv_xml.cpp)
  target_link_libraries(brickray_bricking PRIVATE PkgConfig::BRICKRAY_HDF5)
  target_compile_definitions(brickray_bricking PRIVATE BRICKRAY_HAVE_HDF5=1)
else()
  message(STATUS "HDF5 reader: off (BRICKRAY_WITH_HDF5=${BRICKRAY_WITH_HDF5}, the fuzz build, or "
    "no libhdf5)")
endif()
