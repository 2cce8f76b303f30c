# Volume readers (raw, NRRD, NIfTI, MHD/MHA, TIFF, OpenVDB).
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
  ${CMAKE_CURRENT_SOURCE_DIR}/src/readers/vdb_check.cpp)
set(BRICKRAY_READER_DEPS PkgConfig::OIIO OpenVDB::openvdb ZLIB::ZLIB)
