# Reader tests. They write their inputs with zlib, OpenImageIO and OpenVDB; the OpenVDB and
# ZLIB targets are found again here because imported targets are local to a directory.
find_package(ZLIB REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

brickray_test(test_readers
  SOURCES test_readers.cpp test_readers_stacks.cpp reader_test_files.cpp
  DEPS brickray::bricking PkgConfig::OIIO OpenVDB::openvdb ZLIB::ZLIB)
# The real volumes of scripts/fetch_data.sh default to data-cache/ at the repository root.
target_compile_definitions(test_readers PRIVATE BRICKRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
