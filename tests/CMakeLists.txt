find_package(GTest REQUIRED)
include(GoogleTest)

# brickray_test(name SOURCES ... DEPS ...): one GoogleTest executable, registered with ctest.
function(brickray_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest brickray_test_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  brickray_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "BRICKRAY_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out")
endfunction()

add_library(brickray_test_main STATIC test_main.cpp test_util.cpp)
target_link_libraries(brickray_test_main PUBLIC brickray::core GTest::gtest)
target_include_directories(brickray_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
brickray_warnings(brickray_test_main)
# The GPU render suites' shared set-up (test_scene.h); apart from test_main so that the
# CPU-only suites do not link the renderer.
add_library(brickray_test_scene STATIC test_scene.cpp)
target_link_libraries(brickray_test_scene PUBLIC brickray_test_main brickray::raycast)
brickray_warnings(brickray_test_scene)

brickray_test(test_transfer_function SOURCES test_transfer_function.cpp DEPS brickray::core)
brickray_test(test_generators SOURCES test_generators.cpp DEPS brickray::bricking)
brickray_test(test_gl SOURCES test_gl.cpp DEPS brickray::raycast)
brickray_test(test_render SOURCES test_render.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_page_table SOURCES test_page_table.cpp DEPS brickray::raycast brickray_test_scene brickray_test_vdb)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:brickray>)
# The tool restarts itself with glibc's huge-page tunable, except under a sanitizer.
if(NOT BRICKRAY_SANITIZE AND NOT BRICKRAY_TSAN)
  set_tests_properties(cli PROPERTIES ENVIRONMENT "BRICKRAY_EXPECT_HUGE_PAGES=1")
endif()
add_test(NAME view COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_test.sh $<TARGET_FILE:brickray>)  # under xvfb-run
brickray_test(test_core SOURCES test_core.cpp DEPS brickray::core PkgConfig::OIIO)
# Temporary-and-rename output: real write failures (RLIMIT_FSIZE) leave the previous file.
brickray_test(test_atomic_file SOURCES test_atomic_file.cpp DEPS brickray::core)
# A real kill -9 at seeded random moments of `brick` and `render`: no partial output, ever.
# Release only: a killed process leaves the sanitizers nothing to report, and under them the
# same kills take twice as long (62 s of the CI's asan tests).
if(NOT BRICKRAY_SANITIZE)
  add_test(NAME kill_write COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_test.sh $<TARGET_FILE:brickray>)
endif()

# Bricking-tool suites (readers, .brk format) register themselves here.
include(${CMAKE_CURRENT_SOURCE_DIR}/readers.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/format.cmake)
brickray_test(test_bounds SOURCES test_bounds.cpp test_bounds_brk.cpp bounds_test_util.cpp DEPS brickray::bricking ZLIB::ZLIB PkgConfig::XXHASH_TEST)
brickray_test(test_skip_maps SOURCES test_skip_maps.cpp DEPS brickray::raycast)
brickray_test(test_skipping SOURCES test_skipping.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_jitter SOURCES test_jitter.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_shade SOURCES test_shade.cpp DEPS brickray::raycast brickray_test_scene)
# Oriented volumes (VolumeDesc::direction) drawn by the GPU and the CPU reference.
brickray_test(test_orientation SOURCES test_orientation.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_real_data SOURCES test_real_data.cpp DEPS brickray::raycast)
target_compile_definitions(test_real_data PRIVATE BRICKRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
brickray_test(test_tf2d SOURCES test_tf2d.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_residency SOURCES test_residency.cpp test_streaming_open.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_reference_brk SOURCES test_reference_brk.cpp DEPS brickray::raycast brickray_test_scene)
# Levels of detail on a level set made with OpenVDB in the test (vdb_test_grids.h).
brickray_test(test_distributed SOURCES test_distributed.cpp DEPS brickray::distributed brickray_test_scene)
# Distributed rendering over MPI: one program run under mpirun at 2, 3 and 4 ranks
# (oversubscribed here; as root, as the CI containers run; vader's single-copy off inside them).
if(BRICKRAY_MPI)
  add_executable(test_mpi test_mpi.cpp)
  target_link_libraries(test_mpi PRIVATE brickray::distributed brickray_test_scene GTest::gtest
    brickray_test_main)
  brickray_warnings(test_mpi)
  find_program(BRICKRAY_MPIRUN NAMES mpirun REQUIRED)
  foreach(ranks 2 3 4)
    add_test(NAME mpi_render_np${ranks} COMMAND ${BRICKRAY_MPIRUN} --oversubscribe
      --allow-run-as-root -np ${ranks} $<TARGET_FILE:test_mpi>)
    set_tests_properties(mpi_render_np${ranks} PROPERTIES
      ENVIRONMENT "OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
  endforeach()
  add_test(NAME mpi_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_cli_test.sh
    $<TARGET_FILE:brickray> ${BRICKRAY_MPIRUN})
endif()
brickray_test(test_lod SOURCES test_lod.cpp DEPS brickray::raycast brickray_test_scene brickray_test_vdb)
# The pool's budget plan is a pure function: no GL.
brickray_test(test_pool_plan SOURCES test_pool_plan.cpp DEPS brickray::residency brickray_test_scene)
# The fuzz campaign's findings on the inputs that found them (fuzz/corpus/*/regress-*).
brickray_test(test_fuzz_findings SOURCES test_fuzz_findings.cpp DEPS brickray::raycast)
target_compile_definitions(test_fuzz_findings PRIVATE BRICKRAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The out-of-core soak (issue 15): random view, budget and fault changes; BRICKRAY_SOAK_FRAMES.
# Viewer scripts: their input files resolve beside the script.
brickray_test(test_script SOURCES test_script.cpp DEPS brickray::viewer)
brickray_test(test_soak SOURCES test_soak.cpp soak_reader.cpp DEPS brickray::raycast brickray_test_scene)
# Pre-integrated classification: the GPU table against the double oracle, GPU frames against the
# reference, lossless skipping under it, and what it buys at a coarse step.
brickray_test(test_preintegration SOURCES test_preintegration.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_adaptive_step SOURCES test_adaptive_step.cpp DEPS brickray::raycast brickray_test_scene)
brickray_test(test_profile SOURCES test_profile.cpp DEPS brickray::raycast brickray_test_scene)
# The OpenVDB pre-check (bricking/src/readers/vdb_check.h): valid files of every kind pass and
# read as OpenVDB reads them; huge fields and truncations are one-line IoErrors.
brickray_test(test_vdb_check SOURCES test_vdb_check.cpp DEPS brickray::bricking brickray_test_vdb OpenVDB::openvdb)
target_include_directories(test_vdb_check PRIVATE ${PROJECT_SOURCE_DIR}/bricking/src)

# The HDF5 reader (plain datasets, Imaris) against files h5py writes in the test; only where
# libhdf5 was found (bricking/CMakeLists.txt).
if(TARGET PkgConfig::BRICKRAY_HDF5)
  brickray_test(test_hdf5 SOURCES test_hdf5.cpp DEPS brickray::bricking)
endif()

# The Zarr / OME-Zarr reader against stores python-zarr writes in the test (skipped without it).
brickray_test(test_zarr SOURCES test_zarr.cpp DEPS brickray::bricking)
