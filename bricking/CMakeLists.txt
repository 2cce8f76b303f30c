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

# DICOM input (series of slices, enhanced multi-frame files) through GDCM is optional like HDF5.
# Debian's GDCMConfig.cmake names the gdcm-tools executables, which libgdcm-dev does not ship
# (a warning per tool), so the libraries are found directly. Not in the fuzz build, for
# libhdf5's reason above.
option(BRICKRAY_WITH_GDCM "Read DICOM series where GDCM (libgdcm-dev) is found" ON)
if(BRICKRAY_WITH_GDCM AND NOT BRICKRAY_FUZZ)
  find_path(BRICKRAY_GDCM_INCLUDE gdcmImageRegionReader.h PATH_SUFFIXES gdcm-3.0)
  find_library(BRICKRAY_GDCM_MSFF gdcmMSFF)
  find_library(BRICKRAY_GDCM_DSED gdcmDSED)
  find_library(BRICKRAY_GDCM_COMMON gdcmCommon)
endif()
if(BRICKRAY_GDCM_INCLUDE AND BRICKRAY_GDCM_MSFF AND BRICKRAY_GDCM_DSED AND BRICKRAY_GDCM_COMMON)
  message(STATUS "DICOM reader: GDCM ${BRICKRAY_GDCM_MSFF}")
  add_library(brickray_gdcm INTERFACE IMPORTED GLOBAL)
  target_include_directories(brickray_gdcm SYSTEM INTERFACE ${BRICKRAY_GDCM_INCLUDE})
  target_link_libraries(brickray_gdcm INTERFACE
    ${BRICKRAY_GDCM_MSFF} ${BRICKRAY_GDCM_DSED} ${BRICKRAY_GDCM_COMMON})
  target_sources(brickray_bricking PRIVATE src/readers/dicom.cpp)
  target_link_libraries(brickray_bricking PRIVATE brickray_gdcm)
  target_compile_definitions(brickray_bricking PRIVATE BRICKRAY_HAVE_GDCM=1)
else()
  message(STATUS "DICOM reader: off (BRICKRAY_WITH_GDCM=${BRICKRAY_WITH_GDCM}, the fuzz build, or "
    "no GDCM)")
endif()
