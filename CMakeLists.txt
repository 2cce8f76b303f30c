cmake_minimum_required(VERSION 3.25)
project(brickray VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BRICKRAY_WERROR "Treat warnings as errors" ON)
option(BRICKRAY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BRICKRAY_TSAN "Build with ThreadSanitizer (the tsan preset; see tests/tsan.supp)" OFF)
option(BRICKRAY_TESTS "Build the tests" ON)
# The fuzz preset: clang, libFuzzer, and only core, bricking and the harnesses in fuzz/.
option(BRICKRAY_FUZZ "Build only the libFuzzer harnesses (fuzz/; needs clang)" OFF)
option(BRICKRAY_FUZZ_REPLAY "In the sanitizer build, replay the fuzz corpora as ctest cases" ON)
# mpirun -np N brickray render (distributed/): on by default where OpenMPI is found, except in the
# sanitizer builds (OpenMPI's own allocations are reported as leaks there).
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND AND NOT BRICKRAY_SANITIZE AND NOT BRICKRAY_TSAN AND NOT BRICKRAY_FUZZ)
  option(BRICKRAY_MPI "Build the MPI driver of distributed rendering" ON)
else()
  option(BRICKRAY_MPI "Build the MPI driver of distributed rendering" OFF)
endif()
if(BRICKRAY_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "BRICKRAY_MPI=ON needs MPI (Debian: libopenmpi-dev openmpi-bin)")
endif()

include(cmake/BrickrayTarget.cmake)

# LLVM's lld where it is installed (scripts/setup.sh installs it): it links a test executable in a
# quarter of GNU ld's time, and the builds link about 40 of them. GNU ld otherwise.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld BRICKRAY_HAVE_LLD)
if(BRICKRAY_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
# OpenImageIO's CMake package points at OpenCV headers and fails to configure on Debian 12.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# The viewer (viewer/ only): GLFW windows and Dear ImGui (Debian's static libimgui with its GLFW
# and OpenGL 3 backends).
if(NOT BRICKRAY_FUZZ)
  pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
endif()

if(BRICKRAY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(BRICKRAY_TSAN)
  if(BRICKRAY_SANITIZE)
    message(FATAL_ERROR "ThreadSanitizer and AddressSanitizer cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Shaders are loaded at run time from this folder (or $BRICKRAY_SHADER_DIR), so that a shader
# edit needs no rebuild and a missing or broken shader is reported with its path.
set(BRICKRAY_SHADER_DIR "${CMAKE_CURRENT_SOURCE_DIR}/shaders")

if(BRICKRAY_FUZZ)
  # Coverage instrumentation everywhere; the harnesses link libFuzzer itself (fuzz/).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(bricking)
if(BRICKRAY_FUZZ)
  add_subdirectory(fuzz)  # and nothing else: no GL renderer, viewer, tools or test suites
  return()
endif()
add_subdirectory(residency)
add_subdirectory(raycast)
add_subdirectory(distributed)
add_subdirectory(viewer)
add_subdirectory(tools)
# Before examples/: it registers its programs as tests too (enable_testing() must come first).
if(BRICKRAY_TESTS)
  enable_testing()
endif()
add_subdirectory(examples)

if(BRICKRAY_TESTS)
  add_subdirectory(tests)
  # The harnesses replay their corpora (crash inputs included) as tests in the sanitizer build,
  # where a memory error shows. The fuzz preset runs them on the same corpora under ASan too, so
  # scripts/test.sh turns the replays off when the fuzz stage follows (CI: 24 objects less).
  if(BRICKRAY_SANITIZE AND BRICKRAY_FUZZ_REPLAY)
    add_subdirectory(fuzz)
  endif()
endif()
