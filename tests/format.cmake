# .brk format and bricking-tool tests.
brickray_test(test_format SOURCES test_format.cpp test_format_faults.cpp format_test_util.cpp
  DEPS brickray::bricking)
# The memory test runs the brickray binary in a child process (wait4 gives its peak RSS).
add_dependencies(test_format brickray)
target_compile_definitions(test_format PRIVATE BRICKRAY_EXE="$<TARGET_FILE:brickray>"
  $<$<OR:$<BOOL:${BRICKRAY_SANITIZE}>,$<BOOL:${BRICKRAY_TSAN}>>:BRICKRAY_SANITIZED>)
pkg_check_modules(XXHASH_TEST REQUIRED IMPORTED_TARGET libxxhash)  # corruption tests reseal checksums
find_package(TBB REQUIRED)
target_link_libraries(test_format PRIVATE PkgConfig::XXHASH_TEST TBB::tbb)
add_test(NAME format_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_cli_test.sh $<TARGET_FILE:brickray>)
