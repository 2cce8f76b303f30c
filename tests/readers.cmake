# Reader tests. They write their inputs with zlib, OpenImageIO and OpenVDB; the OpenVDB and
# ZLIB targets are found again here because imported targets are local to a directory.
find_package(ZLIB REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
# Every suite's OpenVDB grids are made in this one object (vdb_test_grids.h has no OpenVDB
# types): OpenVDB's templates cost 30-100 s of compile time in each file that makes a grid.
add_library(brickray_test_vdb STATIC vdb_test_grids.cpp vdb_test_levelset.cpp)
target_link_libraries(brickray_test_vdb PUBLIC glm::glm PRIVATE OpenVDB::openvdb)
brickray_warnings(brickray_test_vdb)

brickray_test(test_readers
  SOURCES test_readers.cpp test_readers_stacks.cpp test_orientation_readers.cpp reader_test_files.cpp
  DEPS brickray::bricking PkgConfig::OIIO brickray_test_vdb ZLIB::ZLIB)
# The real volumes of scripts/fetch_data.sh default to data-cache/ at the repository root.
target_compile_definitions(test_readers PRIVATE BRICKRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The DICOM reader against pydicom's test files and series its script writes (skipped without
# python3-pydicom); only where GDCM was found (bricking/CMakeLists.txt).
if(TARGET brickray_gdcm)
  brickray_test(test_dicom SOURCES test_dicom.cpp DEPS brickray::bricking)
endif()
