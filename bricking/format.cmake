# The .brk file format: writer, reader, slab-wise bricker with levels of detail, verifier.
find_package(TBB REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

set(BRICKRAY_FORMAT_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_slabs.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_tiles.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_metadata.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_output.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_writer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_bands.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_trailer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_file_regions.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/brk_verify.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/checksum.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/codec.cpp)
set(BRICKRAY_FORMAT_DEPS TBB::tbb PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::XXHASH
  nlohmann_json::nlohmann_json)
