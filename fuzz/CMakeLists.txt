# libFuzzer harnesses, one executable per input brickray reads (docs/RELIABILITY.md, "Fuzzing").
# In the fuzz preset (BRICKRAY_FUZZ, clang) they link libFuzzer; in the asan build the same
# harnesses replay their committed corpora, crash inputs kept as regression tests included, as
# the ctest cases fuzz_replay_NAME (replay_main.cpp), so the sanitizer suite checks them (the
# release build leaves them out: the same inputs, without the sanitizers).
find_package(ZLIB REQUIRED)

set(BRICKRAY_FUZZ_HARNESSES brk raw nrrd nifti metaimage tiff vdb zarr tf tf2d camera_path script specs)

add_library(brickray_fuzz_util STATIC fuzz_util.cpp)
target_link_libraries(brickray_fuzz_util PUBLIC brickray::bricking brickray::core)
brickray_warnings(brickray_fuzz_util)

# The parsers that live outside core and bricking: 2D transfer functions and the render settings
# and skipping-method names (raycast), viewer scripts (viewer) and the command line's specs (tools). The fuzz build has no
# GL renderer, viewer or tool, so it compiles just these files.
set(BRICKRAY_FUZZ_TOOLS_SOURCES ${PROJECT_SOURCE_DIR}/tools/render_inputs.cpp)
if(BRICKRAY_FUZZ)
  add_library(brickray_fuzz_parsers STATIC ${BRICKRAY_FUZZ_TOOLS_SOURCES}
    ${PROJECT_SOURCE_DIR}/raycast/src/transfer_function_2d.cpp
    ${PROJECT_SOURCE_DIR}/raycast/src/render_settings.cpp
    ${PROJECT_SOURCE_DIR}/raycast/src/skip_maps.cpp
    ${PROJECT_SOURCE_DIR}/viewer/src/script.cpp)
  target_include_directories(brickray_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/raycast/include
    ${PROJECT_SOURCE_DIR}/viewer/include)
  target_link_libraries(brickray_fuzz_parsers PUBLIC brickray::bricking brickray::core)
else()
  add_library(brickray_fuzz_parsers STATIC ${BRICKRAY_FUZZ_TOOLS_SOURCES})
  target_link_libraries(brickray_fuzz_parsers PUBLIC brickray::viewer brickray::raycast
    brickray::bricking brickray::core)
endif()
target_include_directories(brickray_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(brickray_fuzz_parsers PRIVATE nlohmann_json::nlohmann_json CLI11::CLI11)
brickray_warnings(brickray_fuzz_parsers)

foreach(name ${BRICKRAY_FUZZ_HARNESSES})
  if(BRICKRAY_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${name} COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  target_link_libraries(fuzz_${name} PRIVATE brickray_fuzz_util brickray_fuzz_parsers ZLIB::ZLIB)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/bricking/src)  # checksum.h
  brickray_warnings(fuzz_${name})
endforeach()
