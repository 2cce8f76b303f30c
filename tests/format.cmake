# .brk format and bricking-tool tests.
brickray_test(test_format SOURCES test_format.cpp test_format_faults.cpp test_banded_bricking.cpp
  format_test_util.cpp
  DEPS brickray::bricking)
# The memory test runs the brickray binary in a child process (wait4 gives its peak RSS).
add_dependencies(test_format brickray)
target_compile_definitions(test_format PRIVATE BRICKRAY_EXE="$<TARGET_FILE:brickray>"
  $<$<OR:$<BOOL:${BRICKRAY_SANITIZE}>,$<BOOL:${BRICKRAY_TSAN}>>:BRICKRAY_SANITIZED>)
pkg_check_modules(XXHASH_TEST REQUIRED IMPORTED_TARGET libxxhash)  # corruption tests reseal checksums
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)  # the banded bricking test writes a gzip NRRD
target_link_libraries(test_format PRIVATE PkgConfig::XXHASH_TEST TBB::tbb ZLIB::ZLIB)
add_test(NAME format_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_cli_test.sh $<TARGET_FILE:brickray>)
# The tiled bricking path of sparse sources against the slab path (byte identity), with the
# writer's private headers for the downsampler's shortcut.
brickray_test(test_sparse_bricking SOURCES test_sparse_bricking.cpp
  DEPS brickray::bricking brickray_test_vdb)
target_include_directories(test_sparse_bricking PRIVATE ${PROJECT_SOURCE_DIR}/bricking/src)
# Bricking RSS against width, in forked children (its own binary: no TBB threads before fork).
brickray_test(test_sparse_memory SOURCES test_sparse_memory.cpp
  DEPS brickray::bricking brickray_test_vdb)
target_compile_definitions(test_sparse_memory PRIVATE
  $<$<OR:$<BOOL:${BRICKRAY_SANITIZE}>,$<BOOL:${BRICKRAY_TSAN}>>:BRICKRAY_SANITIZED>)
# Value range and histograms count Empty bricks at their value (the file's and the viewer's).
brickray_test(test_value_range SOURCES test_value_range.cpp
  DEPS brickray::bricking brickray::viewer brickray_test_vdb)
