# Volume readers (raw, NRRD, NIfTI, MHD/MHA, TIFF, OpenVDB, Zarr).
find_package(ZLIB REQUIRED)
# Debian 12 ships FindOpenVDB.cmake but no OpenVDBConfig.cmake; OpenVDB also needs
# libboost-iostreams-dev, which the package does not declare.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

set(BRICKRAY_READER_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/open.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/reader_util.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/byte_reader.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/raw.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/nrrd.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/nifti.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/metaimage.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/tiff.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/vdb.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/vdb_check.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/zarr.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/zarr_metadata.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/zarr_codecs.cpp)
set(BRICKRAY_READER_DEPS PkgConfig::OIIO OpenVDB::openvdb ZLIB::ZLIB)

# Zarr's blosc chunks need libblosc (zstd, lz4 and zlib are linked already); without it the
# reader still builds and says that a blosc chunk needs a build with it.
pkg_check_modules(BRICKRAY_BLOSC QUIET IMPORTED_TARGET blosc)
if(TARGET PkgConfig::BRICKRAY_BLOSC)
  list(APPEND BRICKRAY_READER_DEPS PkgConfig::BRICKRAY_BLOSC)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/readers/zarr_codecs.cpp
    PROPERTIES COMPILE_DEFINITIONS BRICKRAY_HAVE_BLOSC=1)
endif()
